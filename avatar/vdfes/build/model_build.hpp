// The premium rig's model from a character's sketches (design 1.4-1.6 and
// 2, "Live channels"): the base model, its key deformation at every key
// view of the grid, each action set's shape, and the sources' hashes; what
// `toonface vdfes build` writes (avatar/vdfes/model.hpp).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "avatar/vdfes/build/key_deformation.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "avatar/vdfes/model.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

struct ModelBuildReport {
  double base_ms = 0;             // the base model
  std::vector<double> key_ms;     // per key view deformed (not the mirrored ones)
  std::vector<double> action_ms;  // per action set drawn (its front and side)
};

// The neutral key at every (latitude, longitude) of the grid, latitude
// major: key_deformation() from the neutral set's strokes; for a symmetric
// character the negative longitudes the mirrored_pose() of the positive
// ones and each longitude-0 key averaged with its mirror image (it is its
// own). Errors name the view not drawn.
Result<std::vector<KeyPose>> key_poses(const BaseModel& base, const Sketches& sketches,
                                       ModelBuildReport* report = nullptr);

// The model of `sketches`:
// - keys: key_poses();
// - actions: per action set, at the front and the side, the key deformation
//   with its strokes in place of the neutral ones for the components it
//   changes, less the neutral key, on those components' vertices; at the
//   other key views blended from the two by longitude (weight |lon| / 90
//   for the side's); a symmetric character's action on one side ("_r", its
//   components all paired) gives its mirror image on the other ("_l").
// `provenance` is stored as given. Errors name the component or set.
Result<Model> build_model(const Sketches& sketches,
                          std::vector<std::pair<std::string, std::string>> provenance,
                          ModelBuildReport* report = nullptr);

// The same from a character's folder, with the FNV-1a 64 of template.json
// and of every set's SVG as provenance.
Result<Model> build_model(const std::string& folder, ModelBuildReport* report = nullptr);

}  // namespace toonface::vdfes
