#include "daemon/version.hpp"

namespace toonface::daemon {
const char* version() {
  return "0.1.0";
}
}  // namespace toonface::daemon
