// Poses a Character with RigParams and tessellates it into one triangle list
// in pixel coordinates (painter's order), ready for a single draw call.
//
// The 2.5D model: a rigid part's anchor is rotated in 3D (yaw about the
// vertical axis, then pitch), so a part at depth d shifts by about
// d * sin(yaw); decals are foreshortened by how the surface under them
// faces; surface parts (face, fringe) bend with a warp that keeps the
// silhouette; roll then turns the head around the neck pivot. Yaw is clamped
// to +-45 and pitch to +-30 degrees, beyond which a flat rig falls apart.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "avatar/character.hpp"
#include "avatar/geometry.hpp"
#include "avatar/rig_params.hpp"

namespace toonface::avatar {

// Where the head sits in a frame of a given size.
struct FrameLayout {
  double px_per_unit;
  double centre_x_px;
  double centre_y_px;
};
FrameLayout layout_for(int width_px, int height_px);

// Not thread-safe; one per renderer.
class SceneBuilder {
 public:
  // requires: 1 <= width_px, height_px.
  SceneBuilder(Character character, int width_px, int height_px, bool antialias);

  // The posed frame as triangles; valid until the next build().
  std::span<const Vertex> build(const RigParams& params);

  // Part names back to front for these params (the draw order build() uses).
  std::vector<std::string> draw_order(const RigParams& params) const;

 private:
  struct Pose;
  Pose pose_for(const RigParams& params) const;
  std::vector<int> order_for(const Pose& pose) const;

  Character character_;
  FrameLayout layout_;
  MeshBuilder mesh_;
  std::vector<Vec2> outline_;  // scratch, reused every part
};

}  // namespace toonface::avatar
