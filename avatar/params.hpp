// RigParams by name, for the command line.
#pragma once

#include <string_view>

#include "avatar/rig.hpp"
#include "avatar/rig_params.hpp"
#include "common/result.hpp"

namespace toonface::avatar {

// Returns `params` with the parameter `name` set to `value`.
// Names (kParamNames): yaw, pitch, roll (degrees), eye_open_left,
// eye_open_right, brow_left, brow_right, mouth_open, mouth_wide, smile,
// gaze_x, gaze_y, breath; eye_open and brow set both sides; with a rig, also
// its free parameters.
// Accepted range: with a rig, what it draws (its parameter range; yaw and
// pitch also within its head's max_yaw_deg / max_pitch_deg), since anything
// beyond would be clamped; without one, what RigParams holds (angles within
// +-90, mouth_wide and gaze within -1..1, the rest 0..1).
// Fails with an Error naming the parameter and the accepted range when the
// value is outside it (or not finite), and when the name is unknown (a rig
// file's short key such as eye_open_l is answered with the parameter's name).
Result<RigParams> apply_param(RigParams params, std::string_view name, double value,
                              const Rig* rig = nullptr);

}  // namespace toonface::avatar
