#include "avatar/vdfes/poser.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common/check.hpp"

namespace toonface::vdfes {

AxisWeights axis_weights(const std::vector<double>& keys_deg, double angle_deg) {
  TOONFACE_CHECK(!keys_deg.empty(), "axis_weights(): a grid axis with keys");
  if (keys_deg.size() == 1 || angle_deg <= keys_deg.front()) return {0, 0, 1, 0};
  if (angle_deg >= keys_deg.back()) return {keys_deg.size() - 1, keys_deg.size() - 1, 1, 0};
  const auto it = std::upper_bound(keys_deg.begin(), keys_deg.end(), angle_deg);
  const std::size_t hi = static_cast<std::size_t>(it - keys_deg.begin());
  const std::size_t lo = hi - 1;
  const double t = (angle_deg - keys_deg[lo]) / (keys_deg[hi] - keys_deg[lo]);
  return {lo, hi, 1 - t, t};
}

Poser::Poser(const Model& model)
    : model_(&model), vertices_(3 * static_cast<std::size_t>(model.vertex_count)) {
  // The rooms at the front key (the one nearest latitude and longitude 0).
  const AxisWeights la = axis_weights(model.latitudes_deg, 0);
  const AxisWeights lo = axis_weights(model.longitudes_deg, 0);
  const std::vector<float>& front =
      model.keys[model.key_index(la.w_hi > 0.5 ? la.hi : la.lo, lo.w_hi > 0.5 ? lo.hi : lo.lo)];
  const auto extent = [&](const ModelComponent& c, int axis) {
    float lo_v = 1e30f, hi_v = -1e30f;
    for (int v = c.first_vertex; v < c.first_vertex + c.vertex_count; ++v) {
      const float x = front[3 * static_cast<std::size_t>(v) + static_cast<std::size_t>(axis)];
      lo_v = std::min(lo_v, x), hi_v = std::max(hi_v, x);
    }
    return std::pair{lo_v, hi_v};
  };
  for (const ModelComponent& c : model.components) {
    if (!c.gaze || c.parent < 0) continue;
    const ModelComponent& parent = model.components[static_cast<std::size_t>(c.parent)];
    const auto [px0, px1] = extent(parent, 0);
    const auto [py0, py1] = extent(parent, 1);
    const auto [cx0, cx1] = extent(c, 0);
    const auto [cy0, cy1] = extent(c, 1);
    // The parent's plane z = a x + b y + c, least squares (normal equations).
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atz = Eigen::Vector3d::Zero();
    for (int v = parent.first_vertex; v < parent.first_vertex + parent.vertex_count; ++v) {
      const std::size_t k = 3 * static_cast<std::size_t>(v);
      const Eigen::Vector3d row(front[k], front[k + 1], 1.0);
      ata += row * row.transpose();
      atz += row * front[k + 2];
    }
    const Eigen::Vector3d plane = ata.ldlt().solve(atz);
    constexpr float kShare = 0.7f;
    gaze_.push_back({c.first_vertex, c.vertex_count, kShare * std::max(0.0f, cx0 - px0),
                     kShare * std::max(0.0f, px1 - cx1), kShare * std::max(0.0f, cy0 - py0),
                     kShare * std::max(0.0f, py1 - cy1), static_cast<float>(plane.x()),
                     static_cast<float>(plane.y())});
  }
}

std::span<const float> Poser::pose(double latitude_deg, double longitude_deg,
                                   std::span<const double> action_weights, double gaze_x,
                                   double gaze_y) {
  const AxisWeights la = axis_weights(model_->latitudes_deg, latitude_deg);
  const AxisWeights lo = axis_weights(model_->longitudes_deg, longitude_deg);
  std::fill(vertices_.begin(), vertices_.end(), 0.0f);
  const std::size_t lat_keys[2] = {la.lo, la.hi};
  const double lat_w[2] = {la.w_lo, la.w_hi};
  const std::size_t lon_keys[2] = {lo.lo, lo.hi};
  const double lon_w[2] = {lo.w_lo, lo.w_hi};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const float w = static_cast<float>(lat_w[i] * lon_w[j]);
      if (w == 0) continue;
      const std::size_t key = model_->key_index(lat_keys[i], lon_keys[j]);
      const std::vector<float>& k = model_->keys[key];
      for (std::size_t v = 0; v < vertices_.size(); ++v) vertices_[v] += w * k[v];
      for (std::size_t a = 0; a < model_->actions.size() && a < action_weights.size(); ++a) {
        const float wa = w * static_cast<float>(std::clamp(action_weights[a], 0.0, 1.0));
        if (wa == 0) continue;
        const ModelAction& action = model_->actions[a];
        const std::vector<float>& o = action.offsets[key];
        for (std::size_t e = 0; e < action.vertices.size(); ++e) {
          const std::size_t v = 3 * static_cast<std::size_t>(action.vertices[e]);
          vertices_[v] += wa * o[3 * e];
          vertices_[v + 1] += wa * o[3 * e + 1];
          vertices_[v + 2] += wa * o[3 * e + 2];
        }
      }
    }
  double gx = std::isfinite(gaze_x) ? gaze_x : 0, gy = std::isfinite(gaze_y) ? gaze_y : 0;
  if (const double length = std::hypot(gx, gy); length > 1) gx /= length, gy /= length;
  if (gx != 0 || gy != 0)
    for (const GazeRoom& g : gaze_) {
      const float dx = static_cast<float>(gx * (gx > 0 ? g.right : g.left));
      const float dy = static_cast<float>(gy * (gy > 0 ? g.up : g.down));
      const float dz = g.dz_dx * dx + g.dz_dy * dy;
      for (int v = g.first; v < g.first + g.count; ++v) {
        vertices_[3 * static_cast<std::size_t>(v)] += dx;
        vertices_[3 * static_cast<std::size_t>(v) + 1] += dy;
        vertices_[3 * static_cast<std::size_t>(v) + 2] += dz;
      }
    }
  return vertices_;
}

}  // namespace toonface::vdfes
