#include "daemon/toml_guard.hpp"

namespace toonface::daemon {
namespace {

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

bool is_bare_key_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || is_digit(c) || c == '_' || c == '-';
}

bool in_range(unsigned char c, unsigned char lo, unsigned char hi) {
  return c >= lo && c <= hi;
}

// Walks the text once, knowing just enough TOML to tell strings, comments,
// table headers and values apart.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  std::optional<TomlHazard> run() {
    while (i_ < text_.size() && !hazard_) {
      const char c = text_[i_];
      if (c == ' ' || c == '\t' || c == '\r') {
        advance();
      } else if (static_cast<unsigned char>(c) >= 0x80) {
        if (utf8_length() > 0) fail("a non-ASCII character outside a string or comment");
      } else if (c == '#') {
        comment();
      } else if (c == '\n') {
        newline();
        prev_ = '\n';
        if (open_.empty()) line_start_ = true;
      } else if (at_value() && starts_bare_value(c)) {
        bare_value();
      } else if ((c == '"' || c == '\'') && string_may_start()) {
        string(c);
      } else if (c == '[' && open_.empty() && line_start_) {
        header();
      } else if (c == '[' || c == '{') {
        open(c);
      } else if (c == ']' || c == '}') {
        close(c);
      } else {  // a key's characters, '=', '.', ',', and anything out of place
        advance();
      }
      if (c != ' ' && c != '\t' && c != '\r' && c != '\n' && c != '#') {
        line_start_ = false;
        prev_ = c;
      }
    }
    return hazard_;
  }

 private:
  // The length of the valid UTF-8 sequence at i_, or 0 after failing.
  std::size_t utf8_length() {
    const auto byte = [&](std::size_t k) {
      return i_ + k < text_.size() ? static_cast<unsigned char>(text_[i_ + k]) : 0;
    };
    const unsigned char b0 = byte(0), b1 = byte(1);
    const auto cont = [&](std::size_t k) { return in_range(byte(k), 0x80, 0xBF); };
    std::size_t n = 0;
    if (b0 < 0x80) {
      n = 1;
    } else if (in_range(b0, 0xC2, 0xDF)) {
      n = cont(1) ? 2 : 0;
    } else if (in_range(b0, 0xE0, 0xEF)) {
      // No overlong forms (E0 80..9F), no surrogates (ED A0..BF).
      const bool second_ok = b0 == 0xE0   ? in_range(b1, 0xA0, 0xBF)
                             : b0 == 0xED ? in_range(b1, 0x80, 0x9F)
                                          : cont(1);
      n = second_ok && cont(2) ? 3 : 0;
    } else if (in_range(b0, 0xF0, 0xF4)) {
      // No overlong forms (F0 80..8F), nothing above U+10FFFF (F4 90..).
      const bool second_ok = b0 == 0xF0   ? in_range(b1, 0x90, 0xBF)
                             : b0 == 0xF4 ? in_range(b1, 0x80, 0x8F)
                                          : cont(1);
      n = second_ok && cont(2) && cont(3) ? 4 : 0;
    }
    if (n == 0) fail("invalid UTF-8");
    return n;
  }

  // Moves past one character (a whole UTF-8 sequence).
  void advance() {
    const std::size_t n = utf8_length();
    if (n == 0) return;
    i_ += n;
    ++column_;
  }

  void fail(const std::string& problem) {
    if (!hazard_) hazard_ = TomlHazard{line_, column_, problem};
  }

  bool at(std::size_t k, char c) const { return i_ + k < text_.size() && text_[i_ + k] == c; }

  void newline() {
    advance();
    ++line_;
    column_ = 1;
  }

  // Where toml++ reads a value: after '=', or where an array expects its
  // next element.
  bool at_value() const {
    if (prev_ == '=') return true;
    return !open_.empty() && open_.back() == '[' && (prev_ == '[' || prev_ == ',' || prev_ == '\n');
  }

  // Where a quote opens a string (a key, a key segment, a value). Anywhere
  // else toml++ does not see a string: inside a bare value it reads on
  // through quotes and brackets to the next value terminator.
  bool string_may_start() const {
    return prev_ == '\n' || prev_ == '=' || prev_ == '[' || prev_ == '{' || prev_ == ',' ||
           prev_ == '.';
  }

  // Not a string, array, inline table or a character that ends a value
  // (blanks, newlines and comments are taken before this is asked).
  static bool starts_bare_value(char c) {
    return c != '"' && c != '\'' && c != '[' && c != '{' && c != ']' && c != '}' && c != ',';
  }

  // A number, date, time, boolean or anything else unquoted, up to what
  // toml++ takes for its end. Consumes at least its first character.
  void bare_value() {
    date_time();
    while (i_ < text_.size() && !hazard_) {
      const char c = text_[i_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == ']' || c == '}' ||
          c == '#')
        return;
      if (static_cast<unsigned char>(c) >= 0x80) {
        if (utf8_length() > 0) fail("a non-ASCII character outside a string or comment");
        return;
      }
      advance();
    }
  }

  void comment() {
    while (i_ < text_.size() && text_[i_] != '\n' && !hazard_) advance();
  }

  // A string of either kind, single- or multi-line, from its opening quote.
  // Non-ASCII characters are fine in here, as long as they are UTF-8.
  void string(char quote) {
    const bool multi_line = at(1, quote) && at(2, quote);
    for (int k = 0; k < (multi_line ? 3 : 1); ++k) advance();
    while (i_ < text_.size() && !hazard_) {
      const char c = text_[i_];
      if (c == '\n') {
        if (!multi_line) return;  // toml++ reports the unterminated string
        newline();
      } else if (c == '\\' && quote == '"') {
        advance();
        if (multi_line && line_ending_backslash()) continue;
        // No escape is a non-ASCII letter, and toml++ asks whether one is
        // whitespace (a line-ending backslash with blanks after it).
        if (i_ < text_.size() && static_cast<unsigned char>(text_[i_]) >= 0x80) {
          if (utf8_length() > 0) fail("a non-ASCII character right after a backslash");
          return;
        }
        if (i_ < text_.size()) advance();  // the escaped character
      } else if (c == quote) {
        if (!multi_line) {
          advance();
          return;
        }
        // A multi-line string ends at three quotes; up to two more right
        // before them belong to it.
        int run = 0;
        while (at(0, quote) && run < 5) {
          advance();
          ++run;
        }
        if (run >= 3) return;
      } else {
        advance();
      }
    }
  }

  // After a backslash in a multi-line basic string: when only blanks follow
  // it on its line, toml++ skips them and every blank and newline after,
  // classifying each as whitespace, so the first character it stops at must
  // be ASCII. False (nothing consumed) for an ordinary escape.
  bool line_ending_backslash() {
    std::size_t j = i_;
    while (j < text_.size() && (text_[j] == ' ' || text_[j] == '\t' || text_[j] == '\r')) ++j;
    if (j >= text_.size() || text_[j] != '\n') return false;
    while (i_ < text_.size() && !hazard_) {
      const char c = text_[i_];
      if (c == '\n') {
        newline();
      } else if (c == ' ' || c == '\t' || c == '\r') {
        advance();
      } else {
        if (static_cast<unsigned char>(c) >= 0x80 && utf8_length() > 0)
          fail("a non-ASCII character right after a line-ending backslash");
        break;
      }
    }
    return true;
  }

  // "[" or "[[" at the start of a line (outside any value): a key must follow.
  void header() {
    std::size_t j = i_ + 1;
    if (j < text_.size() && text_[j] == '[') ++j;
    while (j < text_.size() && (text_[j] == ' ' || text_[j] == '\t')) ++j;
    if (j >= text_.size() || !(is_bare_key_char(text_[j]) || text_[j] == '"' || text_[j] == '\''))
      return fail("a table header needs a name after '['");
    while (i_ < j) advance();
  }

  void open(char bracket) {
    open_.push_back(bracket);
    advance();
  }

  void close(char bracket) {
    const char opener = bracket == ']' ? '[' : '{';
    if (!open_.empty()) {
      if (open_.back() != opener)
        return fail(std::string("'") + bracket + "' closes a '" + open_.back() + "'");
      open_.pop_back();
    }
    advance();
  }

  // A local date (YYYY-MM-DD) followed by 'T' must go on with a time.
  void date_time() {
    static constexpr std::string_view kShape = "dddd-dd-ddT";
    if (i_ + kShape.size() > text_.size()) return;
    for (std::size_t k = 0; k < kShape.size(); ++k) {
      const char c = text_[i_ + k];
      const bool ok = kShape[k] == 'd'   ? is_digit(c)
                      : kShape[k] == 'T' ? (c == 'T' || c == 't')
                                         : c == kShape[k];
      if (!ok) return;
    }
    const std::size_t after = i_ + kShape.size();
    if (after >= text_.size() || !is_digit(text_[after])) {
      column_ += static_cast<int>(kShape.size()) - 1;
      fail("a date-time needs a time (HH:MM:SS) after its 'T'");
    }
  }

  std::string_view text_;
  std::size_t i_ = 0;
  int line_ = 1;
  int column_ = 1;
  std::string open_;        // the values' open '[' and '{', innermost last
  bool line_start_ = true;  // outside values, nothing but blanks yet on this line
  char prev_ = '\n';        // the last character that was not blank, a comment or in a string
  std::optional<TomlHazard> hazard_;
};

}  // namespace

std::optional<TomlHazard> find_toml_hazard(std::string_view text) {
  return Scanner(text).run();
}

}  // namespace toonface::daemon
