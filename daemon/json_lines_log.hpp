// A log of one JSON value per line: `replay --params-log` (rig parameters of
// every rendered frame) and `run --track-log` (the tracker's output of every
// analysed frame). Both are read back by tests and scripts line by line.
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/result.hpp"

namespace toonface::daemon {

class JsonLinesLog {
 public:
  // kEveryLine: for a daemon, which is usually stopped by a signal; a line
  // at the camera's rate is far below what a disk takes.
  enum class Flush { kEveryLine, kAtClose };

  // Creates or truncates the file, readable by its owner only (0600, also
  // when it existed with a wider mode): the track log holds face landmarks,
  // biometric data. `what` names the log in errors ("the track log").
  // Errors: "PATH: cannot write WHAT: REASON".
  static Result<JsonLinesLog> open(const std::string& path, const std::string& what, Flush flush);
  JsonLinesLog(JsonLinesLog&& other) noexcept;
  JsonLinesLog& operator=(JsonLinesLog&& other) noexcept;
  JsonLinesLog(const JsonLinesLog&) = delete;
  JsonLinesLog& operator=(const JsonLinesLog&) = delete;
  ~JsonLinesLog();

  // Writes one line. Returns the error the first time a write fails, and
  // from then on writes and returns nothing: a caller on a frame thread
  // reports it once and goes on. One thread at a time.
  std::optional<Error> write(const nlohmann::json& line);

  // Flushes and closes. Error "PATH: writing WHAT failed" if this or any
  // write failed. Once only.
  Status close();

 private:
  JsonLinesLog(std::FILE* out, std::string path, std::string what, Flush flush);
  Error failure() const;
  std::FILE* out_ = nullptr;
  std::string path_, what_;
  Flush flush_;
  bool failed_ = false;
};

}  // namespace toonface::daemon
