// One Euro filters (Casiez et al. 2012) on a tracked shape's model
// parameters: the rigid pose (log scale, rotation, translation) apart from
// the non-rigid modes, so a fast head turn passes through the rigid filters
// while expression jitter is removed in the modes (docs/tracker.md).
#pragma once

#include <vector>

#include "common/one_euro.hpp"
#include "tracker/face.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::tracker {

// Per track; not thread-safe (the track thread owns it).
class ShapeSmoother {
 public:
  // rigid: log scale, rotation, and translation in face sizes of the track's
  // first frame; shape: modes in standard deviations (and the residual).
  // rigid.min_cutoff_hz <= 0: no smoothing.
  ShapeSmoother(OneEuroSettings rigid, OneEuroSettings shape);

  // A new track (acquired or re-anchored): the next frame passes unfiltered.
  void reset() { filters_.clear(); }

  // Requires `params` projected on `pdm` (modes clamped or not), and the
  // same `pdm` on every call. dt_s: time since the previous frame; <= 0 (the
  // first frame, or a repeated time stamp) passes the frame unfiltered.
  // Guarantees: the first frame after reset() passes unchanged.
  Landmarks smooth(const PointDistributionModel& pdm, const ShapeParams& params, double dt_s);

 private:
  void seed(const PointDistributionModel& pdm, const ShapeParams& params);

  OneEuroSettings rigid_settings_;
  OneEuroSettings shape_settings_;
  std::vector<OneEuroFilter> filters_;  // scale, rotation, tx, ty, modes..., residual...
  double seed_scale_ = 1;               // the shape's scale when the filters were seeded
};

}  // namespace toonface::tracker
