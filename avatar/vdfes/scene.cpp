#include "avatar/vdfes/scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string_view>

#include "avatar/vdfes/view.hpp"
#include "common/check.hpp"

namespace toonface::vdfes {
namespace {

// Head units toward the viewer (in depth units): less than the 0.01 between
// overlapping decals, or a pupil's outline shows through the lid closed over it.
constexpr float kInkDepthBias = 0.004f / 4;
constexpr double kNeckPivotY = -0.85;  // roll turns the picture about (0, this)

std::array<std::uint8_t, 4> rgba_of(const std::array<float, 3>& c) {
  std::array<std::uint8_t, 4> out{};
  for (std::size_t k = 0; k < 3; ++k)
    out[k] = static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255));
  out[3] = 255;
  return out;
}

}  // namespace

PremiumScene::PremiumScene(std::shared_ptr<const Model> model, PremiumLayout layout, double ink_px,
                           std::array<std::uint8_t, 4> ink_rgba)
    : model_(std::move(model)),
      layout_(layout),
      ink_px_(ink_px),
      ink_rgba_(ink_rgba),
      poser_(*model_) {
  TOONFACE_CHECK(model_ != nullptr, "PremiumScene: a model");
  for (const ModelComponent& c : model_->components) {
    std::map<std::pair<int, int>, Edge> edges;
    for (std::size_t t = 0; t < c.triangles.size(); ++t)
      for (std::size_t k = 0; k < 3; ++k) {
        const int a = c.triangles[t][k], b = c.triangles[t][(k + 1) % 3];
        auto [it, fresh] = edges.try_emplace({std::min(a, b), std::max(a, b)},
                                             Edge{a, b, static_cast<int>(t), -1});
        if (!fresh) it->second.right = static_cast<int>(t);
      }
    std::vector<Edge> list;
    for (const auto& [key, e] : edges) list.push_back(e);
    edges_.push_back(std::move(list));
  }
  camera_.resize(3 * static_cast<std::size_t>(model_->vertex_count));
  normals_.resize(camera_.size());
}

std::vector<double> PremiumScene::action_weights(const avatar::RigParams& p) const {
  std::vector<double> w;
  for (const ModelAction& a : model_->actions) {
    const std::string_view n = a.name;
    double v = 0;
    if (n == "blink_r")
      v = 1 - p.eye_open_right;
    else if (n == "blink_l")
      v = 1 - p.eye_open_left;
    else if (n == "brow_raise_r")
      v = p.brow_right;
    else if (n == "brow_raise_l")
      v = p.brow_left;
    else if (n == "jaw_open")
      v = p.mouth_open;
    w.push_back(std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0);
  }
  return w;
}

PremiumFrame PremiumScene::build(const avatar::RigParams& params) {
  const double yaw = std::isfinite(params.yaw_deg) ? params.yaw_deg : 0;
  const double pitch = std::isfinite(params.pitch_deg) ? params.pitch_deg : 0;
  const double roll =
      (std::isfinite(params.roll_deg) ? params.roll_deg : 0) * std::numbers::pi / 180;
  const std::vector<double> weights = action_weights(params);
  const std::span<const float> v = poser_.pose(-pitch, yaw, weights, params.gaze_x, params.gaze_y);
  const double cr = std::cos(roll), sr = std::sin(roll);
  const std::size_t n = static_cast<std::size_t>(model_->vertex_count);
  for (std::size_t i = 0; i < n; ++i) {
    const Point3 q = to_view({v[3 * i], v[3 * i + 1], v[3 * i + 2]}, -pitch, yaw);
    // Roll > 0 tilts clockwise in the image (y up here), about the neck.
    const double dx = q.x, dy = q.y - kNeckPivotY;
    camera_[3 * i] = static_cast<float>(dx * cr + dy * sr);
    camera_[3 * i + 1] = static_cast<float>(kNeckPivotY - dx * sr + dy * cr);
    camera_[3 * i + 2] = static_cast<float>(q.z);
  }
  std::fill(normals_.begin(), normals_.end(), 0.0f);
  const auto at = [&](int i) {
    const std::size_t k = 3 * static_cast<std::size_t>(i);
    return std::array<float, 3>{camera_[k], camera_[k + 1], camera_[k + 2]};
  };
  const auto face_normal = [&](const std::array<int, 3>& t) {
    const auto a = at(t[0]), b = at(t[1]), c = at(t[2]);
    const float ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    const float vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    return std::array<float, 3>{uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
  };
  for (const ModelComponent& c : model_->components)
    for (const auto& t : c.triangles) {
      const auto nrm = face_normal(t);
      for (int i : t)
        for (std::size_t k = 0; k < 3; ++k) normals_[3 * static_cast<std::size_t>(i) + k] += nrm[k];
    }
  const auto px = [&](int i, float bias) {
    const auto p = at(i);
    return PremiumVertex{static_cast<float>(layout_.centre_x_px + p[0] * layout_.px_per_unit),
                         static_cast<float>(layout_.centre_y_px - p[1] * layout_.px_per_unit),
                         std::clamp(-p[2] / 4 - bias, -1.0f, 1.0f)};
  };

  fills_.clear();
  ink_.clear();
  const float h = static_cast<float>(ink_px_ / 2);
  for (std::size_t ci = 0; ci < model_->components.size(); ++ci) {
    const ModelComponent& c = model_->components[ci];
    const auto colour = rgba_of(c.colour);
    std::vector<bool> front(c.triangles.size());
    for (std::size_t t = 0; t < c.triangles.size(); ++t) {
      const auto nrm = face_normal(c.triangles[t]);
      // Edge-on faces count as turned away: a flat cut seen exactly edge-on
      // (the hair's at latitude 0) has its rim inked.
      front[t] = nrm[2] > 0.05f * std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
      // A closed surface's back is behind its front; a patch is two-sided
      // (an ear seen from behind), shaded by its side toward the viewer.
      if (!front[t] && c.closed) continue;
      const float side = front[t] ? 1.0f : -1.0f;
      for (int i : c.triangles[t]) {
        PremiumVertex pv = px(i, 0);
        const std::size_t k = 3 * static_cast<std::size_t>(i);
        pv.nx = side * normals_[k];
        pv.ny = side * normals_[k + 1];
        pv.nz = side * normals_[k + 2];
        pv.rgba = colour;
        fills_.push_back(pv);
      }
    }
    for (const Edge& e : edges_[ci]) {
      const bool contour = e.right >= 0 && front[static_cast<std::size_t>(e.left)] !=
                                               front[static_cast<std::size_t>(e.right)];
      // Inner edges are not inked; a patch's boundary always is. A flat patch's
      // own contours (the fringe laid on the hair's facets) would be noise:
      // contours are drawn on closed surfaces and extrusions (the nose's
      // profile) only.
      if (e.right >= 0 && (!contour || !c.contours)) continue;
      PremiumVertex a = px(e.a, kInkDepthBias), b = px(e.b, kInkDepthBias);
      const float dx = b.x_px - a.x_px, dy = b.y_px - a.y_px;
      const float len = std::hypot(dx, dy);
      if (len < 1e-4f) continue;
      const float ux = dx / len * h, uy = dy / len * h;  // along, half a width
      const float qx = -uy, qy = ux;                     // across
      PremiumVertex corner[4] = {a, a, b, b};
      const float sx[4] = {-1, 1, -1, 1};
      const float along[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        corner[k].x_px += along[k] * ux + sx[k] * qx;
        corner[k].y_px += along[k] * uy + sx[k] * qy;
        corner[k].across_px = sx[k] * h;
        corner[k].half_px = h;
        corner[k].rgba = ink_rgba_;
      }
      for (int k : {0, 1, 2, 2, 1, 3}) ink_.push_back(corner[k]);
    }
  }
  const std::size_t fills = fills_.size();
  fills_.insert(fills_.end(), ink_.begin(), ink_.end());
  return {fills_, fills};
}

}  // namespace toonface::vdfes
