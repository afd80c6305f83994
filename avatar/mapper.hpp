// From what the tracker measured to what the rig shows.
//
// The mapper knows nothing of landmarks: the daemon fills a Performance from
// the tracker's FaceState. Per channel: for the pose, the user's resting
// head pose is subtracted (the first seconds of tracking, or on request);
// then dead zone, gain, curve and clamp. The expression channels arrive
// already relative to this user where people differ (the tracker's eye,
// brow and mouth baselines) or absolute where a model trained on many people
// scores them (the smile): subtracting a neutral taken from the first
// seconds would erase the grin of someone who grins from the start.
// Between tracked samples it interpolates, so a 15 fps camera drives a
// smooth 30 fps avatar; it eases to a neutral pose when the face is lost and
// back when it returns; and it adds idle life: blinks when the eyes are not
// trusted (or not tracked) and breathing.
//
// The expression channels (smile, eyes, brows, mouth) come from per-frame
// measures nobody has smoothed (the tracker filters landmarks and pose in its
// shape model, not these), so the mapper runs a One Euro filter on each of
// them, once per new sample; the pose channels pass unfiltered.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "avatar/rig_params.hpp"
#include "common/one_euro.hpp"

namespace toonface::avatar {

// The atomic motion parameters of the paper: pose and local expressions.
struct Performance {
  bool tracked = false;
  // Identifies the measurement (e.g. the camera frame number): an update
  // with the same value as the last one is not a new sample. nullopt: every
  // update is a new sample.
  std::optional<std::uint64_t> sample;
  double yaw_deg = 0;
  double pitch_deg = 0;
  double roll_deg = 0;
  double smile_pct = 0;  // 0 (neutral) .. 100 (laugh), absolute, as the tracker gives it
  // The rest are relative to this user's rest (the tracker's baselines):
  double eye_open_left = 1;  // 1 as open as usual .. 0 closed
  double eye_open_right = 1;
  bool eyes_trusted = true;  // false e.g. behind glasses: blink automatically
  double brow_left = 0;      // 0 at rest .. 1 fully raised
  double brow_right = 0;
  double mouth_open = 0;  // 0 at rest .. 1 wide open
};

// y = clamp(sign(x) * scale * (gain * max(0, |x| - dead_zone) / scale)^curve)
// where x is the value (minus the resting pose, for the angles) and scale is
// the channel's full range (max_*_deg for angles, 1 otherwise).
struct ChannelMap {
  double gain = 1;
  double dead_zone = 0;
  double curve = 1;  // > 1 softens small motions, < 1 exaggerates them
  double min = -1e9;
  double max = 1e9;
};

struct MapperSettings {
  double lost_ease_s = 0.6;   // tracked -> neutral
  double found_ease_s = 0.3;  // neutral -> tracked
  double follow_s = 0.05;     // first-order lag toward the interpolated target
  double max_yaw_deg = 40;
  double max_pitch_deg = 30;
  double max_roll_deg = 40;
  // Seconds of tracking averaged into the resting head pose (0: no
  // calibration: the tracker's zero is the rest pose).
  double calibrate_s = 0;
  // eye_open maps the closing (1 - openness relative to neutral): its
  // dead zone ignores small squints, its min/max bound the closing.
  ChannelMap yaw, pitch, roll, smile, eye_open, brow, mouth_open;
  // One Euro filter on each mapped expression channel (0..1 rig units, so
  // beta is per unit/s). min_cutoff_hz 0: no smoothing. A beta of a few
  // units lets a blink (1 -> 0 within a frame or two) through at once while
  // a still face is smoothed at min_cutoff_hz.
  OneEuroSettings expression_filter{.min_cutoff_hz = 0, .beta = 0, .d_cutoff_hz = 1};
  bool interpolate = true;       // between samples (see Mapper)
  bool auto_blink = true;        // when the eyes are untrusted or not tracked
  double blink_interval_s = 4;   // mean; each interval is 0.5..1.5 of it
  double blink_s = 0.16;         // one blink, closed at the middle
  double breath_period_s = 4.5;  // 0: no breathing
};

// Not thread-safe: owned by the render loop.
class Mapper {
 public:
  explicit Mapper(const MapperSettings& settings) : settings_(settings) {
    expression_filters_.fill(OneEuroFilter(settings.expression_filter));
  }

  // Advances the mapper by dt_s seconds (>= 0) toward `performance`.
  RigParams update(const Performance& performance, double dt_s);

  // Takes effect at the next update; changed filter settings restart the
  // filters from the next sample.
  void set_settings(const MapperSettings& settings);
  // Starts a new resting-pose calibration over the next calibrate_s seconds
  // of tracking.
  void recalibrate();
  bool calibrated() const { return calibration_.done; }
  // 0 = fully neutral, 1 = fully following the face.
  double presence() const { return presence_; }

 private:
  struct Calibration {
    bool done = false;
    double seconds = 0;
    double yaw = 0, pitch = 0, roll = 0;
    int samples = 0;
  };
  RigParams target_of(const Performance& p) const;
  void calibrate(const Performance& p, double dt_s);
  double blink(bool needed, double dt_s);
  // Filters the expression channels of a new sample arriving dt_s after the
  // previous one (fresh: after a gap, start the filters again).
  RigParams smooth(RigParams target, double dt_s, bool fresh);

  MapperSettings settings_;
  Calibration calibration_;
  RigParams from_, to_;  // interpolation between the last two samples
  RigParams shown_;      // the interpolated target at the last update
  double since_sample_s_ = 0;
  double sample_interval_s_ = 0;
  std::optional<std::uint64_t> last_sample_;
  RigParams followed_;  // the interpolated target, followed with lag
  double presence_ = 0;
  bool has_target_ = false;
  double blink_clock_s_ = 0;
  double next_blink_s_ = 2;
  std::uint32_t random_ = 12345;
  double breath_phase_ = 0;
  // smile, eye_open_left, eye_open_right, brow_left, brow_right, mouth_open
  std::array<OneEuroFilter, 6> expression_filters_;
};

// Linear blend of every parameter: a at t = 0, b at t = 1.
RigParams blend(const RigParams& a, const RigParams& b, double t);

}  // namespace toonface::avatar
