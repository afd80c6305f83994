// RigParams by name, for the command line and config files.
#pragma once

#include <string_view>

#include "avatar/rig_params.hpp"
#include "common/result.hpp"

namespace toonface::avatar {

// Returns `params` with the parameter `name` set to `value`.
// Names: yaw, pitch, roll (degrees, within +-90); eye_open_left,
// eye_open_right, eye_open (both), brow_left, brow_right, brow (both),
// mouth_open, smile (0..1).
// Fails with an Error naming the parameter when the name is unknown or the
// value is out of range (or not finite).
Result<RigParams> apply_param(RigParams params, std::string_view name, double value);

}  // namespace toonface::avatar
