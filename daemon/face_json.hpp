// The tracking JSON contract (see README, "Tracking JSON").
#pragma once

#include <nlohmann/json.hpp>

#include "tracker/face.hpp"

namespace toonface::daemon {

// {"box_px":[x,y,w,h], "landmarks_px":[[x,y]...68], "pose_deg":{...}, "expression":{...}}
nlohmann::json face_json(const tracker::Face& face);

// {"frame":N, "t_ms":..., "tracked":bool, plus face_json's fields when tracked}
nlohmann::json frame_json(const tracker::FaceState& state);

}  // namespace toonface::daemon
