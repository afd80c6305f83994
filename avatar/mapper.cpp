#include "avatar/mapper.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "common/check.hpp"

namespace toonface::avatar {
namespace {

double lerp(double a, double b, double t) {
  return a + (b - a) * t;
}

double apply(const ChannelMap& m, double x, double scale) {
  const double magnitude = std::max(0.0, std::abs(x) - m.dead_zone) * m.gain;
  double y = magnitude;
  if (m.curve != 1 && scale > 0) y = scale * std::pow(std::min(magnitude / scale, 4.0), m.curve);
  return std::clamp(std::copysign(y, x), m.min, m.max);
}

// Fraction of the remaining distance covered in dt by a first-order lag.
double follow_fraction(double dt_s, double tau_s) {
  if (tau_s <= 0) return 1.0;
  return 1.0 - std::exp(-dt_s / tau_s);
}

}  // namespace

RigParams blend(const RigParams& a, const RigParams& b, double t) {
  RigParams r = b;  // free parameters come from b
  r.yaw_deg = lerp(a.yaw_deg, b.yaw_deg, t);
  r.pitch_deg = lerp(a.pitch_deg, b.pitch_deg, t);
  r.roll_deg = lerp(a.roll_deg, b.roll_deg, t);
  r.eye_open_left = lerp(a.eye_open_left, b.eye_open_left, t);
  r.eye_open_right = lerp(a.eye_open_right, b.eye_open_right, t);
  r.brow_left = lerp(a.brow_left, b.brow_left, t);
  r.brow_right = lerp(a.brow_right, b.brow_right, t);
  r.mouth_open = lerp(a.mouth_open, b.mouth_open, t);
  r.mouth_wide = lerp(a.mouth_wide, b.mouth_wide, t);
  r.smile = lerp(a.smile, b.smile, t);
  r.gaze_x = lerp(a.gaze_x, b.gaze_x, t);
  r.gaze_y = lerp(a.gaze_y, b.gaze_y, t);
  r.breath = lerp(a.breath, b.breath, t);
  return r;
}

void Mapper::set_settings(const MapperSettings& settings) {
  const OneEuroSettings& a = settings_.expression_filter;
  const OneEuroSettings& b = settings.expression_filter;
  const bool filter_changed =
      a.min_cutoff_hz != b.min_cutoff_hz || a.beta != b.beta || a.d_cutoff_hz != b.d_cutoff_hz;
  settings_ = settings;
  if (filter_changed) expression_filters_.fill(OneEuroFilter(b));
}

RigParams Mapper::smooth(RigParams target, double dt_s, bool fresh) {
  if (settings_.expression_filter.min_cutoff_hz <= 0) return target;
  double* channels[] = {&target.smile,     &target.eye_open_left, &target.eye_open_right,
                        &target.brow_left, &target.brow_right,    &target.mouth_open};
  static_assert(std::extent_v<decltype(channels)> ==
                std::tuple_size_v<decltype(expression_filters_)>);
  for (std::size_t i = 0; i < std::extent_v<decltype(channels)>; ++i) {
    OneEuroFilter& f = expression_filters_[i];
    if (fresh) f = OneEuroFilter(settings_.expression_filter);
    // The filter keeps the clamped range: its output is a blend of inputs.
    *channels[i] = f.filter(*channels[i], dt_s);
  }
  return target;
}

void Mapper::recalibrate() {
  calibration_ = Calibration{};
}

void Mapper::calibrate(const Performance& p, double dt_s) {
  Calibration& c = calibration_;
  if (c.done || settings_.calibrate_s <= 0) return;
  ++c.samples;
  const double w = 1.0 / c.samples;  // running means
  c.yaw += (p.yaw_deg - c.yaw) * w;
  c.pitch += (p.pitch_deg - c.pitch) * w;
  c.roll += (p.roll_deg - c.roll) * w;
  c.seconds += dt_s;
  if (c.seconds >= settings_.calibrate_s) c.done = true;
}

RigParams Mapper::target_of(const Performance& p) const {
  const MapperSettings& s = settings_;
  // Until calibrated, the tracker's own zero is neutral.
  const bool cal = calibration_.done;
  const Calibration& c = calibration_;
  RigParams r;
  r.yaw_deg = std::clamp(apply(s.yaw, p.yaw_deg - (cal ? c.yaw : 0), s.max_yaw_deg), -s.max_yaw_deg,
                         s.max_yaw_deg);
  r.pitch_deg = std::clamp(apply(s.pitch, p.pitch_deg - (cal ? c.pitch : 0), s.max_pitch_deg),
                           -s.max_pitch_deg, s.max_pitch_deg);
  r.roll_deg = std::clamp(apply(s.roll, p.roll_deg - (cal ? c.roll : 0), s.max_roll_deg),
                          -s.max_roll_deg, s.max_roll_deg);
  // Absolute: the smile model's 0..100 means the same for everyone.
  r.smile = std::clamp(apply(s.smile, p.smile_pct / 100.0, 1.0), 0.0, 1.0);
  // Eyes: the tracker's openness is already relative to this user's open
  // eye (1 = as open as usual); the channel maps the closing (1 - open) so a
  // dead zone ignores small squints.
  auto eye = [&](double v) {
    if (!p.eyes_trusted) return 1.0;
    const double closing = 1.0 - std::clamp(v, 0.0, 1.0);
    return std::clamp(1.0 - apply(s.eye_open, closing, 1.0), 0.0, 1.0);
  };
  r.eye_open_left = eye(p.eye_open_left);
  r.eye_open_right = eye(p.eye_open_right);
  // Brows and mouth: the tracker measures them above this user's rest.
  r.brow_left = std::clamp(apply(s.brow, p.brow_left, 1.0), 0.0, 1.0);
  r.brow_right = std::clamp(apply(s.brow, p.brow_right, 1.0), 0.0, 1.0);
  r.mouth_open = std::clamp(apply(s.mouth_open, p.mouth_open, 1.0), 0.0, 1.0);
  return r;
}

double Mapper::blink(bool needed, double dt_s) {
  if (!settings_.auto_blink || !needed) {
    blink_clock_s_ = 0;
    return 1.0;
  }
  blink_clock_s_ += dt_s;
  if (blink_clock_s_ >= next_blink_s_ + settings_.blink_s) {
    blink_clock_s_ -= next_blink_s_ + settings_.blink_s;
    random_ = random_ * 1664525u + 1013904223u;  // deterministic, for tests and replays
    next_blink_s_ = settings_.blink_interval_s * (0.5 + (random_ >> 8) / 16777216.0);
  }
  const double t = blink_clock_s_ - next_blink_s_;
  if (t < 0) return 1.0;
  return 1.0 - std::sin(std::numbers::pi * std::min(1.0, t / settings_.blink_s));
}

RigParams Mapper::update(const Performance& performance, double dt_s) {
  TOONFACE_CHECK(dt_s >= 0, "Mapper::update needs a non-negative time step");
  if (performance.tracked) {
    calibrate(performance, dt_s);
    // Time since the last sample's tick, up to (not including) this one.
    if (has_target_) since_sample_s_ += dt_s;
    const bool new_sample = !performance.sample || performance.sample != last_sample_;
    last_sample_ = performance.sample;
    if (new_sample) {
      // The first measurement after a loss is taken as is: easing from the
      // stale pose would swing the head through a pose the user never had.
      const bool fresh = !has_target_ || presence_ <= 0;
      // since_sample_s_ counts from the tick the last sample arrived on, so
      // at 30 fps in and out it is one tick and the sample shows at once.
      sample_interval_s_ = std::clamp(since_sample_s_, 1.0 / 240, 0.25);
      const RigParams target = smooth(target_of(performance), sample_interval_s_, fresh);
      from_ = fresh ? target : shown_;
      to_ = target;
      since_sample_s_ = 0;
    }
    const double progress =
        settings_.interpolate ? std::min(1.0, (since_sample_s_ + dt_s) / sample_interval_s_) : 1.0;
    const RigParams target = blend(from_, to_, progress);
    shown_ = target;
    followed_ = has_target_ && presence_ > 0
                    ? blend(followed_, target, follow_fraction(dt_s, settings_.follow_s))
                    : target;
    has_target_ = true;
    const double rate = settings_.found_ease_s > 0 ? dt_s / settings_.found_ease_s : 1.0;
    presence_ = std::min(1.0, presence_ + rate);
  } else {
    last_sample_.reset();
    const double rate = settings_.lost_ease_s > 0 ? dt_s / settings_.lost_ease_s : 1.0;
    presence_ = std::max(0.0, presence_ - rate);
  }
  // Smoothstep, so the ease starts and ends gently.
  const double t = presence_ * presence_ * (3 - 2 * presence_);
  RigParams out = blend(RigParams{}, followed_, t);
  const double lid = blink(!performance.tracked || !performance.eyes_trusted, dt_s);
  out.eye_open_left = std::min(out.eye_open_left, lid);
  out.eye_open_right = std::min(out.eye_open_right, lid);
  if (settings_.breath_period_s > 0) {
    breath_phase_ = std::fmod(breath_phase_ + dt_s / settings_.breath_period_s, 1.0);
    out.breath = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * breath_phase_);
  }
  return out;
}

}  // namespace toonface::avatar
