// Key deformations (design 1.4 and 2, "The similarity", "Visibility",
// "Stroke matching on patches"; paper 000 eq. (2)): at one key view, each
// component of the base model moved onto that view's strokes, parents
// first, on the base model's connectivity.
#pragma once

#include <string>
#include <vector>

#include "avatar/vdfes/build/base_model.hpp"
#include "avatar/vdfes/build/sketch.hpp"

namespace toonface::vdfes {

// The strokes of `set` at `view`: the drawn view's, or at a mirrored view of
// a symmetric character (longitude < 0, not drawn) the mirror image of the
// drawn view at -longitude, each stroke given to its component's mirror
// partner (its own when it has none), loops reversed to keep their winding.
// Empty when neither is drawn.
std::vector<Stroke> strokes_at(const Sketches& sketches, const SketchSet& set, View view);

// Every component's vertices at one key view, in the base model's order
// and connectivity.
struct KeyPose {
  View view;
  std::vector<std::vector<Eigen::Vector3d>> vertices;  // per component
  // Per component: fitted to its strokes at this view, or carried by its
  // parent (not drawn there, or fewer than 3 of its boundary vertices seen).
  std::vector<bool> fitted;
};

// The base model as it is, at `view`: what the key deformation starts from
// and is measured against.
KeyPose undeformed(const BaseModel& base, View view);

// The key deformation at `view` from its `strokes`, components in order:
// each starts where its parent's displacement carries it (its
// attachment); a drawn patch or extrusion is mapped by the 2D similarity
// (translation, scale, and rotation when both loops are elongated) taking
// its projected boundary onto its drawn loop, in the view's frame; then
// eq. (2) over its own mesh pulls each visible boundary vertex (not behind
// a closed component) onto the closest point of its loop, each contour
// vertex onto its silhouette or profile, within 8 px, keeping depth. The
// template's solver weights per component. Any thread.
KeyPose key_deformation(const BaseModel& base, const Sketches& sketches,
                        const std::vector<Stroke>& strokes, View view);

// A symmetric character's left-right correspondence on the base model: per
// component, where the mirror image of each of its vertices lies on its
// partner's mesh (its own when it has none). Paired components built as
// each other's mirror (base_model.hpp) correspond vertex for vertex.
struct MirrorMap {
  std::vector<int> partner;                         // per component
  std::vector<std::vector<Attachment>> on_partner;  // per component, per vertex
};
MirrorMap mirror_map(const BaseModel& base, const CharacterTemplate& character);

// The key at (latitude, -longitude) from the one at (latitude, longitude)
// (design 2, "Key grid": drawn for longitudes >= 0 and mirrored at build
// time): each vertex the mirror image (x -> -x) of its corresponding point
// on the partner's posed surface. Mirror-symmetric by construction.
KeyPose mirrored_pose(const BaseModel& base, const MirrorMap& map, const KeyPose& pose);

// Key-view reproduction (design 6): per drawn stroke, the two-way distance
// between it and the posed model's curve at the view (a loop role: the
// projected boundary; silhouette and profile: the contour), in px at
// `px_per_unit`: every 0.5 px sample of the stroke to the curve, every
// point of the curve to the stroke (an open stroke's ends aside).
struct StrokeReproduction {
  std::string label;  // component.role
  double mean_px = 0, p95_px = 0, max_px = 0;
};
std::vector<StrokeReproduction> reproduction(const BaseModel& base, const KeyPose& pose,
                                             const std::vector<Stroke>& strokes,
                                             double px_per_unit);

// Triangles of the components fitted at this view whose normal turned by
// more than 90 degrees from the base model's: folds the deformation made.
int folded_triangles(const BaseModel& base, const KeyPose& pose);

}  // namespace toonface::vdfes
