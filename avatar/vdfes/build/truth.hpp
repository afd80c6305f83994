// A scripted character's 3D truth (models/vdfes/author_kid.py writes
// truth.json beside its sketches): the 3D points of every stroke drawn, per
// set and view, before the view's styling. What the builder's curves are
// measured against; an artist's character has none.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "avatar/vdfes/build/character.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

// By "component.role": the points of the strokes drawn in `set` at `view`.
// Errors name the file and what is wrong (not a truth file, version, a
// missing set or view, a bad point). Any thread.
Result<std::map<std::string, std::vector<Eigen::Vector3d>>> read_truth(const std::string& path,
                                                                       const std::string& set,
                                                                       View view);

}  // namespace toonface::vdfes
