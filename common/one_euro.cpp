#include "common/one_euro.hpp"

#include <cmath>
#include <numbers>

namespace toonface {
namespace {

// Smoothing factor of an exponential low-pass with this cutoff (paper eq. 4).
double alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

}  // namespace

double OneEuroFilter::filter(double value, double dt_s) {
  if (!initialised_ || !(dt_s > 0)) {
    initialised_ = true;
    value_ = value;
    speed_ = 0;
    return value;
  }
  const double raw_speed = (value - value_) / dt_s;
  speed_ += alpha(settings_.d_cutoff_hz, dt_s) * (raw_speed - speed_);
  const double cutoff = settings_.min_cutoff_hz + settings_.beta * std::abs(speed_);
  value_ += alpha(cutoff, dt_s) * (value - value_);
  return value_;
}

}  // namespace toonface
