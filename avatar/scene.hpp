// Poses a Rig with RigParams and tessellates it into one triangle list in
// pixel coordinates (painter's order), ready for a single draw call.
//
// Per part, per frame: B = B0 + sum of its blendshapes at the parameter
// values; then its view keys over yaw and pitch (interpolated, Rivers et
// al.'s 2.5D model: offsets, scale, shape and depth per view); then the
// automatic 2.5D pose: a rigid part's anchor is rotated in 3D (yaw about the
// vertical axis, then pitch), so a part at depth d shifts by about
// d * sin(yaw) and near-side features move more than far ones; decals are
// foreshortened by how the surface under them faces and vanish when it faces
// away; surface parts (face, fringe) bend with a warp that keeps the
// silhouette; roll then turns the head around the neck pivot. The draw order
// is the rotated anchor depth plus the view keys' depth, so an ear can pass
// behind the head.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "avatar/geometry.hpp"
#include "avatar/rig.hpp"
#include "avatar/rig_params.hpp"

namespace toonface::avatar {

// Where the head sits in a frame of a given size.
struct FrameLayout {
  double px_per_unit;
  double centre_x_px;
  double centre_y_px;
};
FrameLayout layout_for(int width_px, int height_px);

// The rig's parameter values (indexed like Rig::params, clamped to their
// ranges) for `params`.
std::vector<double> param_values(const Rig& rig, const RigParams& params);

// Not thread-safe; one per renderer.
class SceneBuilder {
 public:
  // requires: 1 <= width_px, height_px.
  SceneBuilder(Rig rig, int width_px, int height_px, bool antialias);

  // The posed frame as triangles; valid until the next build().
  std::span<const Vertex> build(const RigParams& params);

  // Part names back to front for these params (the draw order build() uses).
  std::vector<std::string> draw_order(const RigParams& params);

  // The posed outline (pixels) of part `name` after the last build(), empty
  // when the part is hidden or unknown.
  std::vector<Vec2> posed_outline(const std::string& name) const;

  const Rig& rig() const { return rig_; }

 private:
  void pose_all(const RigParams& params);

  Rig rig_;
  FrameLayout layout_;
  MeshBuilder mesh_;
  // Per part, reused every frame.
  std::vector<std::vector<Vec2>> posed_;
  std::vector<double> depth_key_;
  std::vector<float> opacity_;
  std::vector<bool> visible_;
  std::vector<int> order_;
};

}  // namespace toonface::avatar
