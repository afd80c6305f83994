// RigParams by name, for the command line and config files.
#pragma once

#include <string_view>

#include "avatar/rig.hpp"
#include "avatar/rig_params.hpp"
#include "common/result.hpp"

namespace toonface::avatar {

// Returns `params` with the parameter `name` set to `value`.
// Names: yaw, pitch, roll (degrees, within +-90); eye_open_left (or
// eye_open_l), eye_open_right (eye_open_r), eye_open (both), brow_left
// (brow_l), brow_right (brow_r), brow (both), mouth_open, smile, breath
// (0..1); mouth_wide, gaze_x, gaze_y (-1..1); with a rig, also its free
// parameters (within their declared range).
// Fails with an Error naming the parameter when the name is unknown or the
// value is out of range (or not finite).
Result<RigParams> apply_param(RigParams params, std::string_view name, double value,
                              const Rig* rig = nullptr);

}  // namespace toonface::avatar
