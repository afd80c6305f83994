// From what the tracker measured to what the rig shows.
//
// The mapper knows nothing of landmarks: the daemon fills a Performance from
// the tracker's FaceState. It eases to a neutral pose when the face is lost
// and back when it returns, and follows the measured values with a short time
// constant so a 15 fps camera drives a smooth 30 fps avatar.
#pragma once

#include "avatar/rig_params.hpp"

namespace toonface::avatar {

// The atomic motion parameters of the paper: pose and local expressions.
struct Performance {
  bool tracked = false;
  double yaw_deg = 0;
  double pitch_deg = 0;
  double roll_deg = 0;
  double smile = 0;  // 0..100
  double eye_open_left = 1;
  double eye_open_right = 1;
  double mouth_open = 0;
};

struct MapperSettings {
  double lost_ease_s = 0.6;   // tracked -> neutral
  double found_ease_s = 0.3;  // neutral -> tracked
  double follow_s = 0.05;     // first-order lag toward each new measurement
  double max_yaw_deg = 40;
  double max_pitch_deg = 30;
  double max_roll_deg = 40;
};

// Not thread-safe: owned by the render loop.
class Mapper {
 public:
  explicit Mapper(const MapperSettings& settings) : settings_(settings) {}

  // Advances the mapper by dt_s seconds (>= 0) toward `performance`.
  RigParams update(const Performance& performance, double dt_s);

  void set_settings(const MapperSettings& settings) { settings_ = settings; }
  // 0 = fully neutral, 1 = fully following the face.
  double presence() const { return presence_; }

 private:
  MapperSettings settings_;
  RigParams followed_;  // the last tracked target, followed with lag
  double presence_ = 0;
  bool has_target_ = false;
};

// Linear blend of every parameter: a at t = 0, b at t = 1.
RigParams blend(const RigParams& a, const RigParams& b, double t);

}  // namespace toonface::avatar
