// Small helpers shared by the V4L2 capture source and the loopback sink.
#pragma once

#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace toonface::io::detail {

// ioctl() restarted when a signal interrupts it (the daemon handles SIGTERM).
inline int xioctl(int fd, unsigned long request, void* arg) {
  int rc;
  do {
    rc = ::ioctl(fd, request, arg);
  } while (rc == -1 && errno == EINTR);
  return rc;
}

inline std::string errno_string(int err) {
  return std::strerror(err);
}

}  // namespace toonface::io::detail
