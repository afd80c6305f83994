#include "avatar/vdfes/build/extrude.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "avatar/vdfes/build/feature_curves.hpp"
#include "common/check.hpp"

namespace toonface::vdfes {
namespace {

using Eigen::Vector3d;

// The points where the closed loop crosses height y.
std::vector<Vector3d> crossings_at(const std::vector<Vector3d>& loop, double y) {
  std::vector<Vector3d> out;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vector3d& a = loop[i];
    const Vector3d& b = loop[(i + 1) % loop.size()];
    if ((a.y() > y) == (b.y() > y)) continue;
    out.push_back(a + (y - a.y()) / (b.y() - a.y()) * (b - a));
  }
  return out;
}

}  // namespace

Result<Mesh> extrude_from_profile(const std::vector<Vector3d>& base,
                                  const std::vector<Vector3d>& profile, const Mesh& parent,
                                  const ExtrusionSettings& settings) {
  TOONFACE_CHECK(settings.rows >= 3 && settings.across >= 1,
                 "extrude_from_profile(): >= 3 rows, >= 1 point across");
  if (base.size() < 3 || profile.size() < 2)
    return Error{"an extrusion needs a base loop and a profile"};
  // Rows evenly in height from the profile's top to its lowest point, each
  // at the profile's front-most crossing of its height: where the drawn
  // profile turns back up (a nose's underside curving to the lip) the front
  // part is kept (a front-view row cannot hold an undercut). Even steps
  // along the profile's length instead left the undercut's rows a 50th of a
  // step apart (a quarter of the nose's triangles below 10 degrees, folds
  // at longitude 45).
  const auto [p_lo, p_hi] =
      std::minmax_element(profile.begin(), profile.end(),
                          [](const Vector3d& a, const Vector3d& b) { return a.y() < b.y(); });
  const double top = p_hi->y(), bottom = p_lo->y();
  if (top - bottom <= 1e-12) return Error{"the profile has no height"};
  const auto profile_at = [&](double y) {
    std::optional<Vector3d> best;
    for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
      const Vector3d &a = profile[i], &b = profile[i + 1];
      if ((a.y() > y) == (b.y() > y) && a.y() != y) continue;
      const double t = b.y() != a.y() ? std::clamp((y - a.y()) / (b.y() - a.y()), 0.0, 1.0) : 0.0;
      const Vector3d q = a + t * (b - a);
      if (!best || q.z() > best->z()) best = q;
    }
    return best.value_or(y >= top ? *p_hi : *p_lo);
  };
  const auto [lo, hi] = std::minmax_element(
      base.begin(), base.end(), [](const Vector3d& a, const Vector3d& b) { return a.y() < b.y(); });
  if (hi->y() - lo->y() <= 1e-12) return Error{"the base has no height"};
  for (const Vector3d& p : base)
    if (!front_depth(parent, {p.x(), p.y()})) return Error{"the base is not on its parent"};
  // The profile's span of heights laid onto the base's.
  const auto onto_base = [&](double y_profile) {
    return lo->y() + (y_profile - bottom) * (hi->y() - lo->y()) / (top - bottom);
  };

  Mesh mesh;
  std::vector<std::vector<int>> rows;
  const int across = settings.across;
  for (int k = 0; k < settings.rows; ++k) {
    if (k == 0 || k == settings.rows - 1) {  // the ring's top and bottom
      mesh.vertices.push_back(k == 0 ? *hi : *lo);
      rows.push_back({static_cast<int>(mesh.vertices.size()) - 1});
      continue;
    }
    const double y_profile = top - (top - bottom) * k / (settings.rows - 1);
    const Vector3d p = profile_at(y_profile);
    const double y = onto_base(y_profile);
    auto cross = crossings_at(base, y);
    if (cross.size() < 2)
      return Error{"the base does not span the profile's height " + std::to_string(y)};
    const auto [left, right] =
        std::minmax_element(cross.begin(), cross.end(),
                            [](const Vector3d& a, const Vector3d& b) { return a.x() < b.x(); });
    const double mid = std::clamp(p.x(), left->x(), right->x());
    const auto under_mid = front_depth(parent, {mid, y});
    if (!under_mid)
      return Error{"the parent is not under the profile at height " + std::to_string(y)};
    const double height = std::max(0.0, p.z() - *under_mid);
    std::vector<int> row;
    for (int j = -across; j <= across; ++j) {
      if (j == -across || j == across) {
        mesh.vertices.push_back(j < 0 ? *left : *right);
      } else {
        const double u = std::sin(std::numbers::pi / 2 * std::abs(j) / across);
        const double x = mid + u * ((j < 0 ? left->x() : right->x()) - mid);
        const auto under = front_depth(parent, {x, y});
        if (!under) return Error{"the base is not on its parent"};
        mesh.vertices.emplace_back(x, y, *under + height * std::sqrt(std::max(0.0, 1 - u * u)));
      }
      row.push_back(static_cast<int>(mesh.vertices.size()) - 1);
    }
    rows.push_back(std::move(row));
  }
  // Strips between rows; the end rows are one vertex (fans).
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    const auto &a = rows[k], &b = rows[k + 1];
    if (a.size() == 1) {
      for (std::size_t j = 0; j + 1 < b.size(); ++j)
        mesh.triangles.push_back({a[0], b[j], b[j + 1]});
    } else if (b.size() == 1) {
      for (std::size_t j = 0; j + 1 < a.size(); ++j)
        mesh.triangles.push_back({a[j], b[0], a[j + 1]});
    } else {
      for (std::size_t j = 0; j + 1 < a.size(); ++j) {
        mesh.triangles.push_back({a[j], b[j], b[j + 1]});
        mesh.triangles.push_back({a[j], b[j + 1], a[j + 1]});
      }
    }
  }
  // Toward the viewer (rows run down, columns left to right).
  Vector3d normal = Vector3d::Zero();
  for (const auto& t : mesh.triangles)
    normal += (mesh.vertices[static_cast<std::size_t>(t[1])] -
               mesh.vertices[static_cast<std::size_t>(t[0])])
                  .cross(mesh.vertices[static_cast<std::size_t>(t[2])] -
                         mesh.vertices[static_cast<std::size_t>(t[0])]);
  if (normal.z() < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return mesh;
}

}  // namespace toonface::vdfes
