#include "daemon/json_lines_log.hpp"

#include <utility>

namespace toonface::daemon {

JsonLinesLog::JsonLinesLog(std::ofstream out, std::string path, std::string what, Flush flush)
    : out_(std::move(out)), path_(std::move(path)), what_(std::move(what)), flush_(flush) {}

Result<JsonLinesLog> JsonLinesLog::open(const std::string& path, const std::string& what,
                                        Flush flush) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) return Error{path + ": cannot write " + what};
  return JsonLinesLog(std::move(out), path, what, flush);
}

std::optional<Error> JsonLinesLog::write(const nlohmann::json& line) {
  if (failed_) return std::nullopt;
  out_ << line.dump() << '\n';
  if (flush_ == Flush::kEveryLine) out_.flush();
  if (out_) return std::nullopt;
  failed_ = true;
  return failure();
}

Status JsonLinesLog::close() {
  if (!failed_ && !out_.flush()) failed_ = true;
  out_.close();
  return failed_ ? Status(failure()) : Status::success();
}

Error JsonLinesLog::failure() const {
  return Error{path_ + ": writing " + what_ + " failed"};
}

}  // namespace toonface::daemon
