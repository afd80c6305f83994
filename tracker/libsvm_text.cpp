#include "tracker/libsvm_text.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <set>

namespace toonface::tracker {
namespace {

// Splits on spaces and tabs (libsvm writes "%.17g " with a trailing space).
std::vector<std::string_view> tokens_of(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

// "'TOKEN'". (Built by appending: GCC 12 at -O3 warns falsely, -Wrestrict,
// on "'" + std::string(token) + "'".)
std::string quoted(std::string_view token) {
  std::string out(1, '\'');
  out.append(token);
  out += '\'';
  return out;
}

bool to_int(std::string_view token, int& out) {
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && end == token.data() + token.size();
}

bool to_finite(std::string_view token, double& out) {
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && end == token.data() + token.size() && std::isfinite(out);
}

class Parser {
 public:
  Parser(std::string_view text, int max_feature_index)
      : text_(text), max_index_(max_feature_index) {}

  Result<LibsvmModelText> parse() {
    if (!header()) return Error{error_};
    if (!check_header()) return Error{error_};
    if (!support_vectors()) return Error{error_};
    return std::move(model_);
  }

 private:
  // The next line (without '\r\n'), false at the end of the text.
  bool next_line(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++line_number_;
    return true;
  }

  bool fail(const std::string& problem) {
    error_ = "line " + std::to_string(line_number_) + ": " + problem;
    return false;
  }
  // A problem of the whole text, not of one line.
  bool fail_whole(const std::string& problem) {
    error_ = problem;
    return false;
  }

  bool numbers(const std::vector<std::string_view>& t, const std::string& key,
               std::vector<double>& out) {
    for (std::size_t i = 1; i < t.size(); ++i) {
      double v = 0;
      if (!to_finite(t[i], v)) return fail(key + ": " + quoted(t[i]) + " is not a number");
      out.push_back(v);
    }
    return true;
  }
  bool integers(const std::vector<std::string_view>& t, const std::string& key,
                std::vector<int>& out) {
    for (std::size_t i = 1; i < t.size(); ++i) {
      int v = 0;
      if (!to_int(t[i], v)) return fail(key + ": " + quoted(t[i]) + " is not an integer");
      out.push_back(v);
    }
    return true;
  }
  bool one_integer(const std::vector<std::string_view>& t, const std::string& key, int& out) {
    if (t.size() != 2) return fail(key + ": expected one integer");
    std::vector<int> v;
    if (!integers(t, key, v)) return false;
    out = v[0];
    return true;
  }

  bool header() {
    std::string_view line;
    while (next_line(line)) {
      const auto t = tokens_of(line);
      if (t.empty()) continue;
      const std::string key(t[0]);
      if (key == "SV") {
        if (t.size() != 1) return fail("SV: nothing may follow it on its line");
        return true;
      }
      if (lines_.contains(key)) return fail(key + ": given twice");
      if (key == "svm_type") {
        if (t.size() != 2 || t[1] != "c_svc")
          return fail("svm_type: only c_svc is supported (the models toonface trains)");
      } else if (key == "kernel_type") {
        if (t.size() != 2 || (t[1] != "linear" && t[1] != "rbf"))
          return fail("kernel_type: only linear and rbf are supported");
        model_.rbf = t[1] == "rbf";
      } else if (key == "gamma") {
        std::vector<double> v;
        if (!numbers(t, key, v)) return false;
        if (v.size() != 1 || !(v[0] > 0)) return fail("gamma: expected one number > 0");
        model_.gamma = v[0];
      } else if (key == "degree" || key == "coef0") {
        // Written for other kernels only; harmless, and checked as numbers.
        std::vector<double> v;
        if (!numbers(t, key, v)) return false;
        if (v.size() != 1) return fail(key + ": expected one number");
      } else if (key == "nr_class") {
        if (!one_integer(t, key, model_.class_count)) return false;
        if (model_.class_count < 2 || model_.class_count > kMaxSvmClasses)
          return fail("nr_class: " + std::to_string(model_.class_count) + ", expected 2.." +
                      std::to_string(kMaxSvmClasses));
      } else if (key == "total_sv") {
        if (!one_integer(t, key, total_sv_)) return false;
        if (total_sv_ < 1 || total_sv_ > kMaxSupportVectors)
          return fail("total_sv: " + std::to_string(total_sv_) + ", expected 1.." +
                      std::to_string(kMaxSupportVectors));
      } else if (key == "rho") {
        if (!numbers(t, key, model_.rho)) return false;
      } else if (key == "label") {
        if (!integers(t, key, model_.labels)) return false;
      } else if (key == "probA") {
        if (!numbers(t, key, model_.prob_a)) return false;
      } else if (key == "probB") {
        if (!numbers(t, key, model_.prob_b)) return false;
      } else if (key == "nr_sv") {
        if (!integers(t, key, model_.per_class)) return false;
      } else {
        return fail("unknown keyword " + quoted(key));
      }
      lines_[key] = line_number_;
    }
    return fail_whole("no 'SV' line: the model has no support vectors");
  }

  // Counts are compared once every keyword is in, so their order is free.
  bool check_header() {
    auto at_line = [&](const std::string& key, const std::string& problem) {
      const auto it = lines_.find(key);
      line_number_ = it == lines_.end() ? line_number_ : it->second;
      return fail(problem);
    };
    for (const char* key :
         {"svm_type", "kernel_type", "nr_class", "total_sv", "rho", "label", "nr_sv"}) {
      if (!lines_.contains(key)) return fail_whole(std::string("no '") + key + "' line");
    }
    if (model_.rbf && !lines_.contains("gamma"))
      return fail_whole("no 'gamma' line (needed by the rbf kernel)");
    const std::size_t k = static_cast<std::size_t>(model_.class_count);
    const std::size_t pairs = k * (k - 1) / 2;
    auto count_is = [&](const std::string& key, std::size_t found, std::size_t expected) {
      if (found == expected) return true;
      return at_line(key, key + ": " + std::to_string(found) + " values, expected " +
                              std::to_string(expected));
    };
    if (!count_is("rho", model_.rho.size(), pairs) || !count_is("label", model_.labels.size(), k) ||
        !count_is("nr_sv", model_.per_class.size(), k))
      return false;
    if (lines_.contains("probA") != lines_.contains("probB"))
      return fail_whole("probA and probB come together");
    if (lines_.contains("probA") && (!count_is("probA", model_.prob_a.size(), pairs) ||
                                     !count_is("probB", model_.prob_b.size(), pairs)))
      return false;
    if (std::set<int>(model_.labels.begin(), model_.labels.end()).size() != k)
      return at_line("label", "label: the labels are not distinct");
    long long sum = 0;  // 64 bits: int counts near INT_MAX must not wrap to total_sv
    for (int n : model_.per_class) {
      if (n < 0) return at_line("nr_sv", "nr_sv: a negative count");
      sum += n;
    }
    if (sum != total_sv_)
      return at_line("nr_sv", "nr_sv: the counts add up to " + std::to_string(sum) +
                                  ", total_sv is " + std::to_string(total_sv_));
    return true;
  }

  bool support_vectors() {
    const std::size_t coefs = static_cast<std::size_t>(model_.class_count) - 1;
    std::string_view line;
    model_.first.push_back(0);
    while (next_line(line)) {
      const auto t = tokens_of(line);
      if (t.empty()) continue;
      if (model_.support_vector_count() == static_cast<std::size_t>(total_sv_))
        return fail("more support vectors than total_sv = " + std::to_string(total_sv_));
      if (t.size() < coefs)
        return fail("a support vector needs " + std::to_string(coefs) + " coefficients");
      for (std::size_t i = 0; i < coefs; ++i) {
        double c = 0;
        if (!to_finite(t[i], c)) return fail("coefficient " + quoted(t[i]) + " is not a number");
        model_.coef.push_back(c);
      }
      int previous = 0;
      for (std::size_t i = coefs; i < t.size(); ++i) {
        const std::string_view token = t[i];
        const std::size_t colon = token.find(':');
        int index = 0;
        double value = 0;
        if (colon == std::string_view::npos || !to_int(token.substr(0, colon), index) ||
            !to_finite(token.substr(colon + 1), value))
          return fail(quoted(token) + " is not INDEX:VALUE");
        if (index <= previous)
          return fail("feature index " + std::to_string(index) +
                      " is not above the one before it (indices start at 1 and ascend)");
        if (max_index_ > 0 && index > max_index_)
          return fail("feature index " + std::to_string(index) + ", the model has " +
                      std::to_string(max_index_) + " features");
        previous = index;
        model_.index.push_back(index);
        model_.value.push_back(value);
      }
      model_.first.push_back(model_.index.size());
    }
    if (model_.support_vector_count() != static_cast<std::size_t>(total_sv_))
      return fail_whole(std::to_string(model_.support_vector_count()) +
                        " support vectors, total_sv is " + std::to_string(total_sv_));
    return true;
  }

  std::string_view text_;
  int max_index_;
  std::size_t pos_ = 0;
  int line_number_ = 0;
  int total_sv_ = 0;
  std::map<std::string, int> lines_;  // keyword -> its line
  LibsvmModelText model_;
  std::string error_;
};

}  // namespace

Result<LibsvmModelText> parse_libsvm_text(std::string_view text, int max_feature_index) {
  return Parser(text, max_feature_index).parse();
}

}  // namespace toonface::tracker
