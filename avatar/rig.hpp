// A 2.5D cartoon rig as loaded from a rig file (docs/rig-format.md).
//
// Everything here is in "head units": the face is about 2 wide, origin at
// its centre, x to the image's right, y up, z toward the viewer. Outlines
// are triangulated once at load; a frame only moves their vertices
// (blendshapes, view keys, the 2.5D pose), so the triangle lists stay valid.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avatar/geometry.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {
struct Model;
}

namespace toonface::avatar {

inline constexpr int kRigFormatVersion = 1;
inline constexpr std::string_view kRigFormatName = "toonface-rig";

// The parameters every rig has, in this order (indices into Rig::params);
// a rig may add free parameters after them.
enum StandardParam : int {
  kYaw,
  kPitch,
  kRoll,
  kEyeOpenL,
  kEyeOpenR,
  kBrowL,
  kBrowR,
  kMouthOpen,
  kMouthWide,
  kSmile,
  kGazeX,
  kGazeY,
  kBreath,
  kStandardParamCount
};
// The rig file's keys for them (a blendshape's "param", "parameters"): short
// `_l`/`_r` suffixes, which mirror_of swaps.
inline constexpr std::array<std::string_view, kStandardParamCount> kStandardParamNames = {
    "yaw",        "pitch",      "roll",  "eye_open_l", "eye_open_r", "brow_l", "brow_r",
    "mouth_open", "mouth_wide", "smile", "gaze_x",     "gaze_y",     "breath"};
// Their names everywhere outside rig files: `render -p`, the params log,
// the docs (and RigParams' fields).
inline constexpr std::array<std::string_view, kStandardParamCount> kParamNames = {
    "yaw",       "pitch",      "roll",       "eye_open_left", "eye_open_right",
    "brow_left", "brow_right", "mouth_open", "mouth_wide",    "smile",
    "gaze_x",    "gaze_y",     "breath"};

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

struct ParamRange {
  std::string name;
  double min = 0;
  double max = 1;
  double rest = 0;  // the value at which every blendshape is zero
};

// How the head pose moves a part.
enum class Attachment {
  kBody,     // not moved by the head (neck, shoulders)
  kRigid,    // moves as a whole with its 3D-rotated anchor (eyes, ears, hair back)
  kSurface,  // each vertex follows the face-surface warp, which keeps the
             // silhouette in place while the middle turns (face, fringe)
};

// A blendshape along one parameter: vertex offsets from B0 at key values,
// linearly interpolated between neighbouring keys and held past the ends.
// The rest value is always one of the keys, with zero offsets.
struct Blendshape {
  int param = 0;
  std::vector<double> at;                  // ascending
  std::vector<std::vector<Vec2>> offsets;  // per key, per vertex
};

// A scalar (opacity) keyed on one parameter, piecewise linear.
struct ScalarKeys {
  int param = -1;  // -1: constant values[0]
  std::vector<double> at;
  std::vector<double> values;
};

// The part seen from one view angle, relative to the rest view (Rivers et
// al.'s 2.5D keys): applied after the blendshapes as
// p' = (p + shape[i]) * scale + offset, and depth moves the draw-order key.
struct ViewKey {
  double angle_deg = 0;
  Vec2 offset;
  Vec2 scale = {1, 1};
  double depth = 0;
  std::vector<Vec2> shape;  // empty, or one offset per vertex
};

struct Stroke {
  Rgba colour;
  double width = 0;  // head units
  int from = 0;      // outline vertices [from, to) are stroked
  int to = 0;
  bool closed = true;
};

struct Part {
  std::string name;
  std::vector<Vec2> base;                    // B0: the outline relative to the anchor
  std::vector<int> triangles;                // 3 indices into base per triangle
  std::vector<std::array<int, 3>> aa_edges;  // per triangle: outline edges (i -> i+1) to
                                             // anti-alias against, -1 unused
  bool convex = false;
  std::vector<Rgba> colours;  // per base vertex (a gradient is evaluated at load)
  bool filled = true;
  std::optional<Stroke> stroke;
  Vec3 anchor;  // also the part's depth for the draw order
  Attachment attachment = Attachment::kRigid;
  bool decal = false;  // foreshortened by how the surface at the anchor faces
  std::vector<Blendshape> blendshapes;
  ScalarKeys opacity;             // default: constant 1
  std::vector<ViewKey> yaw_keys;  // ascending angle, including the rest key at 0
  std::vector<ViewKey> pitch_keys;
  int clip = -1;  // index of the part whose fill clips this one
};

struct Rig {
  // A premium rig (a built VDFES model, docs/vdfes.md): set, and `parts`
  // empty; the renderer draws the model instead. Shared, immutable: a rig is
  // copied between threads and the model is a megabyte.
  std::shared_ptr<const vdfes::Model> premium;
  std::string name;
  std::string origin;              // the file it came from
  std::vector<ParamRange> params;  // kStandardParamNames first, then free ones
  Vec2 head_radii = {1.0, 1.05};   // the ellipse the surface warp bends
  double surface_depth = 0.8;      // depth of the face surface at its centre
  Vec2 neck_pivot = {0, -0.85};    // roll turns the head around this point
  double max_yaw_deg = 45;         // a flat rig falls apart beyond these
  double max_pitch_deg = 30;
  std::vector<Part> parts;  // back to front at rest (ties in depth keep this order)

  // -1 when absent.
  int param_index(std::string_view name) const;
  int part_index(std::string_view name) const;
};

// Parses a rig file. Fails with "FILE: part 'NAME': problem" (or
// "FILE: problem" for whole-file problems) for malformed JSON, a wrong format
// name or version, unknown keys or parameters, bad meshes (too few points,
// non-finite values, self-intersecting outlines, blendshape vertex counts
// that differ from B0), bad colours and missing or cyclic clip targets.
// Never aborts on bad input. Thread-safe (no shared state).
// A path ending in ".vdfes" is a premium rig: vdfes::read_model()'s model
// with the standard parameters (yaw -90..90, pitch -45..45).
Result<Rig> load_rig(const std::string& path);
// The standard parameters' ranges, kStandardParamNames order.
std::vector<ParamRange> standard_params();
Result<Rig> parse_rig(std::string_view json_text, const std::string& origin);

// The rig file shipped as `name` ("kid", "cat") in the source tree's
// models/rigs/ (the daemon resolves installed copies itself).
std::string builtin_rig_path(std::string_view name);

}  // namespace toonface::avatar
