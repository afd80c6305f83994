// A VDFES character's template (docs/vdfes.md, "The sketches"): what the
// sketches of one character hold and how each component is built. One
// template.json per character folder, beside one SVG per expression set.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace toonface::vdfes {

inline constexpr int kTemplateVersion = 1;

// How a component's surface is made (design 2): a closed surface inflated
// from silhouettes (skull, hair), a patch inside a boundary curve (eyes,
// brows, mouth), a surface extruded from a base ring along a profile (the
// nose), a curve alone (a lash line).
enum class ComponentType { kClosed, kPatch, kExtrude, kCurve };

// Where a component's depth comes from: inflation of the front and side
// silhouettes; the parent's surface under it (decals); its own front and
// side strokes matched by height; its mirror partner's.
enum class DepthRule { kInflate, kSurface, kProfile, kMirror };

// Which two points the per-view similarity maps onto the stroke's: an open
// curve's ends, a loop's extremes along its principal axis.
enum class AnchorRule { kEnds, kExtremes };

struct SolverWeights {
  double laplacian = 1.0;   // wl of eq. (1) and (2)
  double constraint = 4.0;  // wc
  int iterations = 8;
};

struct Component {
  std::string name;
  ComponentType type = ComponentType::kClosed;
  std::string parent;              // "" for the root
  std::vector<std::string> roles;  // the stroke roles it is drawn with
  DepthRule depth = DepthRule::kInflate;
  AnchorRule anchors = AnchorRule::kExtremes;
  std::string mirror;                     // its left/right partner, "" if none
  std::array<double, 3> colour{1, 1, 1};  // sRGB 0..1, from "#rrggbb"
  bool gaze = false;                      // follows the gaze within its parent (a pupil in its eye)
  SolverWeights solver;
};

// A stroke role: whether its stroke is a closed loop, and at which views a
// neutral set must draw it (the base model is built from these).
struct RoleRule {
  bool closed = false;
  bool at_front = false;
  bool at_side = false;
};
// silhouette (closed; front and side), outline and base (closed; front),
// profile (open; side), curve (open; front). nullopt for another name.
std::optional<RoleRule> role_rule(const std::string& role);

struct View {
  double latitude_deg = 0;
  double longitude_deg = 0;
  bool operator==(const View&) const = default;
};

// An expression set: one SVG drawn at every key view of the grid (the
// neutral, drawn first) or at the front and side alone (an emotion or an
// action shape, retargeted to the other views).
struct ExpressionSet {
  std::string name;
  std::string svg;  // the file, relative to the template's folder
  bool every_view = true;
  std::vector<std::string> changes;  // the components it may change (empty: any)
};

struct CharacterTemplate {
  std::string name;
  std::array<double, 3> box_min{}, box_max{};  // the 3D bounding box, head units
  bool symmetric = true;
  std::vector<double> latitudes_deg;   // ascending
  std::vector<double> longitudes_deg;  // ascending
  std::vector<ExpressionSet> sets;     // sets[0] is "neutral"
  std::vector<Component> components;   // parents before children

  const Component* find(const std::string& component) const;
  // The views a set must draw: the grid's (longitudes >= 0 alone for a
  // symmetric character: the rest are mirrored), or front and side.
  std::vector<View> views_of(const ExpressionSet& set) const;
};

// The template in `text` (the file `origin`). Every problem is one error
// naming the file and the key: not JSON, not a template, a version other
// than kTemplateVersion, an unknown key, a missing or mistyped value, an
// unknown type, depth rule or role, a parent or mirror naming no earlier
// component (or not mutual), a grid without the front and side views, no
// "neutral" set first. Any thread.
Result<CharacterTemplate> parse_template(const std::string& text, const std::string& origin);
Result<CharacterTemplate> read_template(const std::string& path);

}  // namespace toonface::vdfes
