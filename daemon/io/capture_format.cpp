#include "daemon/io/capture_format.hpp"

#include <cmath>
#include <cstdlib>

#include "common/check.hpp"

namespace toonface::io {

std::size_t choose_capture_format(const std::vector<CaptureFormatOffer>& offers, int width_px,
                                  int height_px, double fps) {
  TOONFACE_CHECK(!offers.empty(), "choose_capture_format needs at least one offer");
  const double wanted = static_cast<double>(width_px) * height_px;
  const auto size_gap = [&](const CaptureFormatOffer& o) {
    return std::abs(static_cast<double>(o.width_px) * o.height_px - wanted);
  };
  double nearest = size_gap(offers[0]);
  for (const CaptureFormatOffer& o : offers) nearest = std::min(nearest, size_gap(o));
  std::size_t fastest = offers.size();
  for (std::size_t i = 0; i < offers.size(); ++i) {
    const CaptureFormatOffer& o = offers[i];
    if (size_gap(o) > nearest) continue;
    if (o.max_fps == 0 || o.max_fps >= 0.97 * fps) return i;
    if (fastest == offers.size() || o.max_fps > offers[fastest].max_fps) fastest = i;
  }
  return fastest;
}

}  // namespace toonface::io
