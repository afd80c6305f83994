// Programming-error checks that stay on in release builds.
//
// Expected failures (bad input, missing devices) are Result/Status values;
// TOONFACE_CHECK is for broken invariants only, and aborts with the
// condition, the message and the source location.
#pragma once

#include <string_view>

namespace toonface::detail {
[[noreturn]] void check_failed(const char* condition, std::string_view message, const char* file,
                               int line);
}  // namespace toonface::detail

#define TOONFACE_CHECK(condition, message)                                         \
  do {                                                                             \
    if (!(condition)) [[unlikely]]                                                 \
      ::toonface::detail::check_failed(#condition, (message), __FILE__, __LINE__); \
  } while (false)
