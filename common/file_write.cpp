#include "common/file_write.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace toonface {

Status write_file_replacing(const std::string& path, std::string_view text, std::string_view what,
                            mode_t mode) {
  auto failed = [&](int error) {
    return Error{path + ": cannot write " + std::string(what) + ": " + std::strerror(error)};
  };
  std::string temporary = path + ".XXXXXX";
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) return failed(errno);
  bool ok = ::fchmod(fd, mode) == 0;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  const int write_errno = errno;
  if (::close(fd) != 0) ok = false;
  if (ok && ::rename(temporary.c_str(), path.c_str()) == 0) return Status::success();
  const int error = ok ? errno : write_errno;
  ::unlink(temporary.c_str());
  return failed(error);
}

}  // namespace toonface
