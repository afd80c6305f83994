// The premium rig's shape at a viewpoint (design 1.5 and 2; paper 000 eq.
// (4)): the key views of the grid cell around it blended bilinearly, the
// action shapes added on top.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "avatar/vdfes/model.hpp"

namespace toonface::vdfes {

// Along one axis of the grid: the two keys around `angle_deg` and their
// weights (barycentric: w_lo + w_hi = 1), the angle clamped to the grid's
// ends (there the end key holds, weight 1). Requires ascending keys.
struct AxisWeights {
  std::size_t lo = 0, hi = 0;
  double w_lo = 1, w_hi = 0;
};
AxisWeights axis_weights(const std::vector<double>& keys_deg, double angle_deg);

// Poses one model; owns the posed vertices. One per render thread.
class Poser {
 public:
  // Requires a model that parse_model() accepted; it must outlive the poser.
  explicit Poser(const Model& model);

  // The vertices (3 floats each, head units before the view's rotation) at
  // (latitude, longitude) = (-pitch, yaw): sum over the cell's corners of
  // w_lat w_lon (key + sum_a weight_a offset_a). `action_weights` holds one
  // weight per model action (0..1; fewer: the rest 0). Then each gaze
  // component (a pupil) moved within its parent by (`gaze_x`, `gaze_y`)
  // (x toward the image's right, y up; a vector longer than 1 shortened to
  // 1) times the room its parent leaves it that way at the front key (70%
  // of the gap between their extents), sliding along the parent's plane
  // (else it sinks into the eye's curve). Valid until the next call. Exact
  // at a key view (no action, no gaze); continuous across cells.
  std::span<const float> pose(double latitude_deg, double longitude_deg,
                              std::span<const double> action_weights = {}, double gaze_x = 0,
                              double gaze_y = 0);

 private:
  const Model* model_;
  std::vector<float> vertices_;
  struct GazeRoom {
    int first = 0, count = 0;                     // the component's vertices
    float left = 0, right = 0, down = 0, up = 0;  // head units it may move each way
    float dz_dx = 0, dz_dy = 0;  // the parent's slope (a plane fitted to it): it slides on it
  };
  std::vector<GazeRoom> gaze_;
};

}  // namespace toonface::vdfes
