// The boundary curves of a character's features in 3D (design 2, "Depth
// of feature boundaries"): a decal's front-view loop lifted onto its
// parent's surface; a mirrored component's curve from its partner's.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "avatar/vdfes/build/closed_surface.hpp"
#include "avatar/vdfes/build/svg.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

// Where the ray from the viewer through (x, y) of the front view first
// meets the mesh (the largest z of its crossings with the triangles that
// face the viewer, not edge-on: normal within 84 degrees of the view;
// `surface` is closed and oriented outward); nullopt when it misses.
std::optional<double> front_depth(const Mesh& surface, Point2 xy);

// Where a decal at (x, y) of the front view lies on `surface`: its
// front_depth(), or where the surface does not cover the point (a fringe
// hanging below the hair) the depth of the surface's edge straight above or
// below it (half a head unit at most); nullopt beyond that.
std::optional<double> decal_depth(const Mesh& surface, Point2 xy);

// Each point of the front-view curve on `surface` (the front-most crossing
// along the view ray), pushed `offset` toward the viewer: a decal's
// boundary (eyes, brows, mouth, a fringe on the hair). A point the surface
// does not cover (a fringe hanging below the hair) takes the depth of the
// surface's edge straight above or below it (else of the curve's nearest
// covered point); errors when it covers none. Any thread.
Result<std::vector<Eigen::Vector3d>> lift_onto_surface(const std::vector<Point2>& front,
                                                       const Mesh& surface, double offset);

// How far a decal stands out of its nearest closed ancestor, head units:
// 0.01 per level below it, and on a patch (whose decals overlap) 0.01
// more per earlier sibling (the template lists them back to front: an
// eye's lid over its pupil, not at its depth). Requires a component of
// `character`.
double decal_offset(const CharacterTemplate& character, const Component& component);

// The mirror image about x = 0 (a symmetric character's partner), in
// reverse order so that a loop keeps its winding. Any thread.
std::vector<Eigen::Vector3d> mirrored(const std::vector<Eigen::Vector3d>& curve);

// Every feature boundary in 3D, by "component.role":
// - surface (a decal): its front-view stroke lifted onto the surface of its
//   nearest closed ancestor (`closed`: the fitted meshes by name), 0.01
//   head units toward the viewer per level below it (an eye on the skull,
//   a pupil on the eye);
// - profile, a patch (an ear): its front and side loops, each split into
//   two branches at its top and bottom, matched by height; of the two ways
//   to pair the branches, the one whose 3D loop is flatter (an ear is about
//   planar; the other pairing twists it);
// - profile, an extrusion (the nose): its base lifted onto the parent's
//   surface (no offset), its side-view profile in the mid-plane (x = 0);
// - mirror: its partner's curves mirrored about x = 0.
// Errors name the component. Any thread.
struct FeatureCurve {
  std::vector<Eigen::Vector3d> points;
  bool closed = true;
};
Result<std::map<std::string, FeatureCurve>> feature_curves(
    const Sketches& sketches, const std::map<std::string, Mesh>& closed);

// Distances, in px at `px_per_unit`, from each truth point to the closest
// point of the (closed when `closed`) polyline: mean and max.
struct CurveError {
  double mean_px = 0;
  double max_px = 0;
};
CurveError curve_error(const std::vector<Eigen::Vector3d>& truth,
                       const std::vector<Eigen::Vector3d>& curve, bool closed, double px_per_unit);

}  // namespace toonface::vdfes
