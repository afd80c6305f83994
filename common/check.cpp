#include "common/check.hpp"

#include <cstdio>
#include <cstdlib>

namespace toonface::detail {

void check_failed(const char* condition, std::string_view message, const char* file, int line) {
  std::fprintf(stderr, "toonface: internal error at %s:%d: check '%s' failed: %.*s\n", file, line,
               condition, static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
  std::abort();
}

}  // namespace toonface::detail
