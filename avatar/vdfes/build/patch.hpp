// A patch component's surface inside its 3D boundary loop (design 2,
// "Patches"): the loop resampled, ear-clipped in its best-fit plane,
// flipped to Delaunay, then two levels of OpenMesh's modified butterfly
// with the new boundary vertices put back on the loop by curve parameter
// (Levin's combined scheme in its simplest form); a decal's interior laid
// on its parent's surface.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "avatar/vdfes/build/closed_surface.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

struct PatchSettings {
  int boundary_points = 16;   // the loop resampled to at least this many (12-16)
  double max_edge = 0.08;     // ... and more where an edge would be longer (head units)
  int levels = 2;             // modified butterfly levels
  double min_angle_deg = 20;  // interior points until no triangle is thinner (sharp corners aside)
  int smoothing_rounds = 20;
  double collapse_below_deg = 3;  // triangles still thinner lose their shortest edge // in-plane
                                  // Laplacian smoothing of the interior after subdivision
};

// A point's depth on the parent (front_depth() of its mesh plus the decal's
// offset), or nullopt to leave the subdivided surface where it is.
using DepthOnParent = std::function<std::optional<double>(double x, double y)>;

// The patch inside `loop` (a closed 3D curve of >= 3 points). Its boundary
// vertices lie on the loop, in its order; interior vertices are moved onto
// the parent where `on_parent` gives a depth. Errors when the loop has no
// area in its plane or crosses itself there. Any thread.
Result<Mesh> patch_inside(const std::vector<Eigen::Vector3d>& loop, const PatchSettings& settings,
                          const DepthOnParent& on_parent = {});

// The boundary loops of a mesh (each as vertex indices in order): a patch
// has exactly one.
std::vector<std::vector<int>> boundary_loops(const Mesh& mesh);

// The smallest angle of any triangle, degrees: how thin the thinnest is.
double smallest_angle_deg(const Mesh& mesh);

// The share of triangles whose smallest angle is below `angle_deg`.
double thin_share(const Mesh& mesh, double angle_deg);

}  // namespace toonface::vdfes
