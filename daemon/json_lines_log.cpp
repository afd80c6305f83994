#include "daemon/json_lines_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace toonface::daemon {

JsonLinesLog::JsonLinesLog(std::FILE* out, std::string path, std::string what, Flush flush)
    : out_(out), path_(std::move(path)), what_(std::move(what)), flush_(flush) {}

JsonLinesLog::JsonLinesLog(JsonLinesLog&& other) noexcept
    : out_(std::exchange(other.out_, nullptr)),
      path_(std::move(other.path_)),
      what_(std::move(other.what_)),
      flush_(other.flush_),
      failed_(other.failed_) {}

JsonLinesLog& JsonLinesLog::operator=(JsonLinesLog&& other) noexcept {
  if (this != &other) {
    if (out_ != nullptr) std::fclose(out_);
    out_ = std::exchange(other.out_, nullptr);
    path_ = std::move(other.path_);
    what_ = std::move(other.what_);
    flush_ = other.flush_;
    failed_ = other.failed_;
  }
  return *this;
}

JsonLinesLog::~JsonLinesLog() {
  if (out_ != nullptr) std::fclose(out_);
}

Result<JsonLinesLog> JsonLinesLog::open(const std::string& path, const std::string& what,
                                        Flush flush) {
  // 0600 whatever the umask, also for a file that existed with a wider mode:
  // these logs hold what a face did (the track log its landmarks).
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return Error{path + ": cannot write " + what + ": " + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && (st.st_mode & 0077) != 0 &&
      ::fchmod(fd, 0600) != 0) {
    const int error = errno;
    ::close(fd);
    return Error{path + ": cannot make " + what + " private (mode 0600): " + std::strerror(error)};
  }
  std::FILE* out = ::fdopen(fd, "w");
  if (out == nullptr) {
    const int error = errno;
    ::close(fd);
    return Error{path + ": cannot write " + what + ": " + std::strerror(error)};
  }
  return JsonLinesLog(out, path, what, flush);
}

std::optional<Error> JsonLinesLog::write(const nlohmann::json& line) {
  if (failed_) return std::nullopt;
  const std::string text = line.dump() + '\n';
  bool ok = std::fwrite(text.data(), 1, text.size(), out_) == text.size();
  if (ok && flush_ == Flush::kEveryLine) ok = std::fflush(out_) == 0;
  if (ok) return std::nullopt;
  failed_ = true;
  return failure();
}

Status JsonLinesLog::close() {
  if (out_ != nullptr) {
    if (std::fclose(out_) != 0) failed_ = true;
    out_ = nullptr;
  }
  return failed_ ? Status(failure()) : Status::success();
}

Error JsonLinesLog::failure() const {
  return Error{path_ + ": writing " + what_ + " failed"};
}

}  // namespace toonface::daemon
