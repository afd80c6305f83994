// The VDFES view space (docs/vdfes.md): a viewpoint (latitude, longitude)
// as the head's rotation, the same rotation the 2.5D renderer applies
// (avatar/scene.cpp: yaw about the vertical axis, then pitch), so that
// longitude = yaw and latitude = -pitch. Head units, x right, y up, z toward
// the viewer; orthographic projection drops z.
#pragma once

#include <cmath>
#include <numbers>

namespace toonface::vdfes {

struct Point3 {
  double x = 0, y = 0, z = 0;
};

// `p` as seen from the viewpoint: rotated by yaw = longitude, then by
// pitch = -latitude. Any thread.
inline Point3 to_view(Point3 p, double latitude_deg, double longitude_deg) {
  const double yaw = longitude_deg * std::numbers::pi / 180;
  const double pitch = -latitude_deg * std::numbers::pi / 180;
  const double x1 = p.x * std::cos(yaw) - p.z * std::sin(yaw);
  const double z1 = p.x * std::sin(yaw) + p.z * std::cos(yaw);
  return {x1, p.y * std::cos(pitch) + z1 * std::sin(pitch),
          -p.y * std::sin(pitch) + z1 * std::cos(pitch)};
}

// The inverse: a point of the view's frame back in the head's (undo the
// pitch, then the yaw). Any thread.
inline Point3 from_view(Point3 q, double latitude_deg, double longitude_deg) {
  const double yaw = longitude_deg * std::numbers::pi / 180;
  const double pitch = -latitude_deg * std::numbers::pi / 180;
  const double y = q.y * std::cos(pitch) - q.z * std::sin(pitch);
  const double z1 = q.y * std::sin(pitch) + q.z * std::cos(pitch);
  return {q.x * std::cos(yaw) + z1 * std::sin(yaw), y, -q.x * std::sin(yaw) + z1 * std::cos(yaw)};
}

}  // namespace toonface::vdfes
