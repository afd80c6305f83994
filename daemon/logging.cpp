#include "daemon/logging.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string_view>

namespace toonface::daemon {
namespace {

// "%*" -> "<N>", the sd-daemon(3) priority prefix.
class SyslogPriorityFlag : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&,
              spdlog::memory_buf_t& dest) override {
    int priority = 6;
    switch (msg.level) {
      case spdlog::level::trace:
      case spdlog::level::debug:
        priority = 7;
        break;
      case spdlog::level::info:
        priority = 6;
        break;
      case spdlog::level::warn:
        priority = 4;
        break;
      case spdlog::level::err:
        priority = 3;
        break;
      case spdlog::level::critical:
        priority = 2;
        break;
      default:
        break;
    }
    const char text[4] = {'<', static_cast<char>('0' + priority), '>', '\0'};
    dest.append(text, text + 3);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<SyslogPriorityFlag>();
  }
};

constexpr std::string_view kCommandLoggerName = "toonface.command";

std::unique_ptr<spdlog::pattern_formatter> pattern(const std::string& text) {
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  formatter->add_flag<SyslogPriorityFlag>('*').set_pattern(text);
  return formatter;
}

// One sink holds one formatter, so the two kinds of line (log lines, the
// command's own "toonface: ..." lines) are told apart by their logger.
class LineFormatter : public spdlog::formatter {
 public:
  explicit LineFormatter(bool journal)
      : journal_(journal),
        log_(pattern(journal ? "%*%v" : "%Y-%m-%d %H:%M:%S.%e %l: %v")),
        command_(pattern(journal ? "%*toonface: %v" : "toonface: %v")) {}
  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    (msg.logger_name == kCommandLoggerName ? command_ : log_)->format(msg, dest);
  }
  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<LineFormatter>(journal_);
  }

 private:
  bool journal_;
  std::unique_ptr<spdlog::pattern_formatter> log_;
  std::unique_ptr<spdlog::pattern_formatter> command_;
};

// Set once by setup_logging(), before other threads exist; not in spdlog's
// registry, so spdlog::set_level() cannot silence it.
std::shared_ptr<spdlog::logger> g_command_logger;

void print_line(spdlog::level::level_enum level, const std::string& message) {
  if (g_command_logger == nullptr) {
    std::fprintf(stderr, "toonface: %s\n", message.c_str());
    return;
  }
  g_command_logger->log(level, "{}", message);
}

}  // namespace

bool stderr_is_journal() {
  const char* value = std::getenv("JOURNAL_STREAM");
  if (value == nullptr) return false;
  const std::string_view text(value);
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) return false;
  unsigned long long device = 0, inode = 0;
  const char* end = text.data() + text.size();
  const auto d = std::from_chars(text.data(), text.data() + colon, device);
  const auto i = std::from_chars(text.data() + colon + 1, end, inode);
  if (d.ec != std::errc() || d.ptr != text.data() + colon || i.ec != std::errc() || i.ptr != end)
    return false;
  struct stat st {};
  if (fstat(STDERR_FILENO, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == device &&
         static_cast<unsigned long long>(st.st_ino) == inode;
}

void setup_logging(const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  sink->set_formatter(std::make_unique<LineFormatter>(stderr_is_journal()));
  auto logger = std::make_shared<spdlog::logger>("toonface", sink);
  spdlog::set_default_logger(logger);
  g_command_logger = std::make_shared<spdlog::logger>(std::string(kCommandLoggerName), sink);
  g_command_logger->set_level(spdlog::level::trace);
  g_command_logger->flush_on(spdlog::level::trace);
  set_log_level(level);
}

void set_log_level(const std::string& level) {
  spdlog::default_logger()->set_level(spdlog::level::from_str(level));
  spdlog::default_logger()->flush_on(spdlog::level::trace);
}

void print_error(const std::string& message) {
  print_line(spdlog::level::err, message);
}

void print_warning(const std::string& message) {
  print_line(spdlog::level::warn, message);
}

}  // namespace toonface::daemon
