#include "common/file_read.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace toonface {
namespace {

std::string limit_text(std::uintmax_t bytes) {
  if (bytes >= (1u << 20) && bytes % (1u << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

// An open regular file, or the error naming why not.
class CheckedFile {
 public:
  CheckedFile(const std::string& path, std::uintmax_t max_bytes, std::string_view what) {
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a
    // writer. O_NOCTTY: a terminal must not become our controlling one.
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd_ < 0) {
      error_ = path + ": cannot read the " + std::string(what) + ": " + std::strerror(errno);
      return;
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      error_ = path + ": cannot read the " + std::string(what) + ": " + std::strerror(errno);
    } else if (!S_ISREG(st.st_mode)) {
      error_ = path + ": the " + std::string(what) + " is " + special_file_kind(st.st_mode) +
               ", not a regular file";
    } else if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
      error_ = too_big(path, max_bytes, what);
    }
  }
  ~CheckedFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  CheckedFile(const CheckedFile&) = delete;
  CheckedFile& operator=(const CheckedFile&) = delete;

  static std::string too_big(const std::string& path, std::uintmax_t max_bytes,
                             std::string_view what) {
    return path + ": the " + std::string(what) + " is larger than its limit of " +
           limit_text(max_bytes);
  }

  int fd() const { return fd_; }
  const std::string& error() const { return error_; }

 private:
  int fd_ = -1;
  std::string error_;
};

}  // namespace

Result<std::string> read_regular_file(const std::string& path, std::uintmax_t max_bytes,
                                      std::string_view what) {
  CheckedFile file(path, max_bytes, what);
  if (!file.error().empty()) return Error{file.error()};
  // Bounded by the limit, not by st_size: a file may grow while it is read,
  // and some regular files (in /proc) report no size at all.
  std::string text;
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(file.fd(), buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{path + ": cannot read the " + std::string(what) + ": " + std::strerror(errno)};
    }
    if (text.size() + static_cast<std::size_t>(n) > max_bytes)
      return Error{CheckedFile::too_big(path, max_bytes, what)};
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

Status check_regular_file(const std::string& path, std::uintmax_t max_bytes,
                          std::string_view what) {
  CheckedFile file(path, max_bytes, what);
  if (!file.error().empty()) return Error{file.error()};
  return Status::success();
}

const char* special_file_kind(unsigned int st_mode) {
  const auto mode = static_cast<mode_t>(st_mode);
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

}  // namespace toonface
