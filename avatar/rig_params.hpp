// What drives the cartoon: the rig's parameters after mapping.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace toonface::avatar {

// Angles in degrees (same signs as the tracker's head pose: yaw > 0 turns the
// character toward the image's left, pitch > 0 lifts the chin, roll > 0
// tilts clockwise in the image). gaze_x/gaze_y and mouth_wide are -1..1
// (gaze_x > 0 looks toward the image's right, gaze_y > 0 up, mouth_wide > 0
// wide, < 0 puckered); every other parameter is 0..1.
struct RigParams {
  double yaw_deg = 0;
  double pitch_deg = 0;
  double roll_deg = 0;
  double eye_open_left = 1;  // image's left
  double eye_open_right = 1;
  double brow_left = 0;  // 0 rest .. 1 raised
  double brow_right = 0;
  double mouth_open = 0;
  double mouth_wide = 0;
  double smile = 0;  // 0 neutral .. 1 full smile
  double gaze_x = 0;
  double gaze_y = 0;
  double breath = 0;  // 0 exhaled .. 1 inhaled
  // A rig's free parameters by name (unknown names are ignored by rigs that
  // do not declare them).
  std::vector<std::pair<std::string, double>> extra;
};

}  // namespace toonface::avatar
