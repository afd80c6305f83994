#include "avatar/vdfes/poser.hpp"

#include <algorithm>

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
    : model_(&model), vertices_(3 * static_cast<std::size_t>(model.vertex_count)) {}

std::span<const float> Poser::pose(double latitude_deg, double longitude_deg,
                                   std::span<const double> action_weights) {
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
  return vertices_;
}

}  // namespace toonface::vdfes
