#include "avatar/mapper.hpp"

#include <algorithm>
#include <cmath>

#include "common/check.hpp"

namespace toonface::avatar {
namespace {

double lerp(double a, double b, double t) {
  return a + (b - a) * t;
}

RigParams target_of(const Performance& p, const MapperSettings& s) {
  RigParams r;
  r.yaw_deg = std::clamp(p.yaw_deg, -s.max_yaw_deg, s.max_yaw_deg);
  r.pitch_deg = std::clamp(p.pitch_deg, -s.max_pitch_deg, s.max_pitch_deg);
  r.roll_deg = std::clamp(p.roll_deg, -s.max_roll_deg, s.max_roll_deg);
  r.smile = std::clamp(p.smile / 100.0, 0.0, 1.0);
  r.eye_open_left = std::clamp(p.eye_open_left, 0.0, 1.0);
  r.eye_open_right = std::clamp(p.eye_open_right, 0.0, 1.0);
  r.mouth_open = std::clamp(p.mouth_open, 0.0, 1.0);
  return r;
}

// Fraction of the remaining distance covered in dt by a first-order lag.
double follow_fraction(double dt_s, double tau_s) {
  if (tau_s <= 0) return 1.0;
  return 1.0 - std::exp(-dt_s / tau_s);
}

}  // namespace

RigParams blend(const RigParams& a, const RigParams& b, double t) {
  RigParams r;
  r.yaw_deg = lerp(a.yaw_deg, b.yaw_deg, t);
  r.pitch_deg = lerp(a.pitch_deg, b.pitch_deg, t);
  r.roll_deg = lerp(a.roll_deg, b.roll_deg, t);
  r.eye_open_left = lerp(a.eye_open_left, b.eye_open_left, t);
  r.eye_open_right = lerp(a.eye_open_right, b.eye_open_right, t);
  r.brow_left = lerp(a.brow_left, b.brow_left, t);
  r.brow_right = lerp(a.brow_right, b.brow_right, t);
  r.mouth_open = lerp(a.mouth_open, b.mouth_open, t);
  r.smile = lerp(a.smile, b.smile, t);
  return r;
}

RigParams Mapper::update(const Performance& performance, double dt_s) {
  TOONFACE_CHECK(dt_s >= 0, "Mapper::update needs a non-negative time step");
  if (performance.tracked) {
    const RigParams target = target_of(performance, settings_);
    // The first measurement after a loss is taken as is: easing from the
    // stale pose would swing the head through a pose the user never had.
    followed_ = has_target_ && presence_ > 0
                    ? blend(followed_, target, follow_fraction(dt_s, settings_.follow_s))
                    : target;
    has_target_ = true;
    const double rate = settings_.found_ease_s > 0 ? dt_s / settings_.found_ease_s : 1.0;
    presence_ = std::min(1.0, presence_ + rate);
  } else {
    const double rate = settings_.lost_ease_s > 0 ? dt_s / settings_.lost_ease_s : 1.0;
    presence_ = std::max(0.0, presence_ - rate);
  }
  // Smoothstep, so the ease starts and ends gently.
  const double t = presence_ * presence_ * (3 - 2 * presence_);
  return blend(RigParams{}, followed_, t);
}

}  // namespace toonface::avatar
