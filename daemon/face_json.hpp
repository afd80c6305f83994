// The tracking JSON contract (see README, "Tracking JSON").
#pragma once

#include <nlohmann/json.hpp>

#include "avatar/rig_params.hpp"
#include "tracker/face.hpp"

namespace toonface::daemon {

// {"box_px":[x,y,w,h], "confidence":0..1, "landmarks_px":[[x,y]...68],
//  "pose_deg":{...}, "expression":{...}}
nlohmann::json face_json(const tracker::Face& face);

// {"frame":N, "t_ms":..., "tracked":bool, "confidence":0..1 (0 when not
// tracked), plus face_json's other fields when tracked}
nlohmann::json frame_json(const tracker::FaceState& state);

// The rig parameters drawn, by the names `toonface render -p NAME=VALUE`
// takes (angles in degrees), so a logged frame can be drawn again.
nlohmann::json rig_params_json(const avatar::RigParams& params);

}  // namespace toonface::daemon
