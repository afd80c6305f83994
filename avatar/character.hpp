// A cartoon character as data: layered 2D parts with depths.
//
// Why data and not code: a later rig-file loader produces this same
// structure, so the scene builder must not know any particular character.
// Units are "head units": the face is about 2 wide, origin at its centre,
// x to the image's right, y up, z toward the viewer.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "avatar/geometry.hpp"

namespace toonface::avatar {

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

// Which side's parameters drive a part (eye_open_left, brow_left, ...).
// Left is the image's left, as in RigParams.
enum class Side { kNone, kLeft, kRight };

// How the head pose moves a part.
enum class Attachment {
  kBody,     // not moved by the head (neck, shoulders)
  kRigid,    // moves as a whole with its 3D-rotated anchor (eyes, ears, hair back)
  kSurface,  // each vertex follows the face-surface warp, which keeps the
             // silhouette in place while the middle turns (face, fringe)
};

// Shapes are in head units relative to the part's anchor.
struct EllipseShape {
  Vec2 centre;
  Vec2 radii;
};
struct PolygonShape {  // closed, simple
  std::vector<Vec2> points;
  Triangulation triangulation = Triangulation::kEarClip;
};
struct BandShape {  // region between two x-monotone curves, both left->right
  std::vector<Vec2> upper;
  std::vector<Vec2> lower;
};
// Skin-coloured lid over an eye of `eye_radii` (centred at the anchor): at
// eye_open 1 only a thin rim above the eye, at 0 it covers the whole eye.
// Its stroke is the lash line along the lid's lower edge.
struct EyelidShape {
  Vec2 eye_radii;
  double margin = 0.045;  // how far past the eye's outline the lid reaches
};
// Mouth interior between two lip curves; at mouth_open 0 and smile 0 it has
// no area and its stroke alone draws the closed mouth's line.
struct MouthShape {
  double half_width = 0.21;
  double max_open = 0.3;  // interior height at mouth_open 1
  double rest_corner_lift = 0.02;
  double smile_corner_lift = 0.08;
};
using Shape = std::variant<EllipseShape, PolygonShape, BandShape, EyelidShape, MouthShape>;

struct Part {
  std::string name;
  Shape shape;
  Vec3 anchor;  // also the part's depth for the draw order
  Attachment attachment = Attachment::kRigid;
  bool decal = false;  // foreshortened by how the surface at the anchor faces
  Side side = Side::kNone;
  double brow_lift = 0;  // head units up at brow = 1
  // Fraction the part's height shrinks by (about its anchor) as its side's
  // eye closes: a blinking eye squashes, so the closed lid is a gentle arc.
  double blink_squash = 0;
  Rgba fill = {};
  Rgba stroke = {0, 0, 0, 0};
  double stroke_width = 0;  // head units; 0 = no stroke
};

struct Character {
  std::string name;
  // The ellipse the surface warp bends (roughly the face outline) and the
  // depth of the face surface at its centre.
  Vec2 head_radii = {1.0, 1.05};
  double surface_depth = 0.8;
  Vec2 neck_pivot = {0, -0.85};  // roll turns the head around this point
  // Back to front at rest; the pose re-sorts by rotated depth (ties keep
  // this order).
  std::vector<Part> parts;
};

// The built-in character (a round-faced kid with a brown bob), symmetric
// about x = 0 so yaw +t and -t are mirror images.
Character default_character();

// The mirror image of `part` about x = 0 (left <-> right side).
Part mirrored(const Part& part, std::string name);

}  // namespace toonface::avatar
