#include "tracker/shape_smoother.hpp"

#include <cmath>

namespace toonface::tracker {

ShapeSmoother::ShapeSmoother(OneEuroSettings rigid, OneEuroSettings shape)
    : rigid_settings_(rigid), shape_settings_(shape) {}

Landmarks ShapeSmoother::smooth(const PointDistributionModel& pdm, const ShapeParams& params,
                                double dt_s) {
  if (filters_.empty() || rigid_settings_.min_cutoff_hz <= 0 || dt_s <= 0) {
    if (filters_.empty()) seed(pdm, params);
    return reconstruct(pdm, params);
  }
  ShapeParams p = params;
  size_t k = 0;
  p.rigid.scale = std::exp(filters_[k++].filter(std::log(p.rigid.scale), dt_s));
  p.rigid.rotation_rad = filters_[k++].filter(p.rigid.rotation_rad, dt_s);
  // Position in face sizes of the track's first frame: a constant unit, so
  // the raw scale's jitter does not pass into the position.
  p.rigid.tx_px = filters_[k++].filter(p.rigid.tx_px / seed_scale_, dt_s) * seed_scale_;
  p.rigid.ty_px = filters_[k++].filter(p.rigid.ty_px / seed_scale_, dt_s) * seed_scale_;
  for (size_t m = 0; m < p.modes.size(); ++m) {
    const double sigma = std::sqrt(pdm.variances[m]);
    p.modes[m] = filters_[k++].filter(p.modes[m] / sigma, dt_s) * sigma;
  }
  // The residual is a few hundredths of a model unit: scaled up so the
  // shape filter's speed threshold (beta) sees it on the modes' scale.
  for (double& r : p.residual) r = filters_[k++].filter(r * 10.0, dt_s) / 10.0;
  return reconstruct(pdm, p);
}

void ShapeSmoother::seed(const PointDistributionModel& pdm, const ShapeParams& p) {
  filters_.clear();
  for (int i = 0; i < 4; ++i) filters_.emplace_back(rigid_settings_);
  for (size_t m = 0; m < p.modes.size() + kShapeDims; ++m) filters_.emplace_back(shape_settings_);
  seed_scale_ = p.rigid.scale;
  size_t k = 0;
  filters_[k++].filter(std::log(seed_scale_), 0);
  filters_[k++].filter(p.rigid.rotation_rad, 0);
  filters_[k++].filter(p.rigid.tx_px / seed_scale_, 0);
  filters_[k++].filter(p.rigid.ty_px / seed_scale_, 0);
  for (size_t m = 0; m < p.modes.size(); ++m)
    filters_[k++].filter(p.modes[m] / std::sqrt(pdm.variances[m]), 0);
  for (double r : p.residual) filters_[k++].filter(r * 10.0, 0);
}

}  // namespace toonface::tracker
