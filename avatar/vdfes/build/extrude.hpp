// An extruded component's surface (design 2, "Other features (nose) by
// extrusion"; Teddy's extrusion in its simplest form): rows across the base
// ring, evenly in the profile stroke's height, each raised toward the
// viewer by the profile's height there and falling off across the ring as a
// half ellipse.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "avatar/vdfes/build/mesh.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

struct ExtrusionSettings {
  int rows = 16;   // evenly in height
  int across = 6;  // points each side of the mid-line per row
};

// The surface over `base` (a closed loop on `parent`, front view x and y)
// raised by `profile` (an open curve in the side view's plane; where it
// turns back in height, an undercut, its front-most part): rows evenly in
// height, the profile's span of heights laid onto the base's (an
// artist's front outline and side profile need not start and end at the
// same heights); at each row's height the mid-line vertex at the profile's
// x and depth (its height above the parent kept), the others at
// u = sin(pi/2 j/across) of the way to the ring's crossing on that side,
// at the parent's depth plus the height times sqrt(1 - u^2); the ring's
// crossings themselves on the base loop, its top and bottom one vertex
// each. One disc, oriented toward the viewer, its boundary on the base.
// Errors when the profile or the base has no height or the base is not on
// the parent. Any thread.
Result<Mesh> extrude_from_profile(const std::vector<Eigen::Vector3d>& base,
                                  const std::vector<Eigen::Vector3d>& profile, const Mesh& parent,
                                  const ExtrusionSettings& settings = {});

}  // namespace toonface::vdfes
