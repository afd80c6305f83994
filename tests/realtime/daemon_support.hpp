// Running `toonface run` from tests: its config, and waiting on its log.
#pragma once

#include <chrono>
#include <optional>
#include <regex>
#include <string>
#include <thread>

#include "tests/integration/helpers.hpp"

namespace toonface::testing {

inline std::string config_text(const std::string& clip, const std::string& out,
                               const std::string& extra) {
  return "[input]\nsource = \"" + clip +
         "\"\nrealtime = true\nloop = true\n[output]\ntargets = [\"" + out + "\"]\n" + extra;
}

// Waits (up to `timeout`) until the daemon's log so far satisfies `done`.
template <typename Done>
bool wait_for_log(const Process& daemon, Done done,
                  std::chrono::seconds timeout = std::chrono::seconds(30)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done(daemon.err_so_far())) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

inline int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The "running" line the daemon logs once per pipeline start.
inline int starts_in(const std::string& err) {
  static const std::regex line("(^|\n)[^\n]*(info: |<6>)running(\n|$)");
  return static_cast<int>(
      std::distance(std::sregex_iterator(err.begin(), err.end(), line), std::sregex_iterator()));
}

// Until the daemon has logged "running" `times` times: once per pipeline start.
inline bool started(const Process& daemon, int times) {
  return wait_for_log(daemon, [times](const std::string& err) { return starts_in(err) >= times; });
}

// Until the daemon has logged `text` (`times` times).
inline bool logged(const Process& daemon, const std::string& text, int times = 1) {
  return wait_for_log(daemon, [&](const std::string& err) { return count_of(err, text) >= times; });
}

// The time of day, in seconds, of the first log line containing `text`
// ("2026-01-02 10:11:12.345 info: ..."), for a log written to a file.
inline std::optional<double> log_time_s(const std::string& err, const std::string& text) {
  static const std::regex stamp(R"(^\S+ (\d\d):(\d\d):(\d\d\.\d+) )");
  for (const std::string& line : lines_of(err)) {
    if (line.find(text) == std::string::npos) continue;
    std::smatch m;
    if (!std::regex_search(line, m, stamp)) return std::nullopt;
    return std::stod(m[1]) * 3600 + std::stod(m[2]) * 60 + std::stod(m[3]);
  }
  return std::nullopt;
}

}  // namespace toonface::testing
