#pragma once

namespace toonface::daemon {
const char* version();
}  // namespace toonface::daemon
