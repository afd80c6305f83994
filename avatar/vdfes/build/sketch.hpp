// A character's sketches as the builder takes them (docs/vdfes.md, "The
// sketches"): per expression set, per key view, the labelled strokes in
// head units of that view's image plane, aligned by the view's bounding-box
// rectangle. Checked against the template: every malformed input is one
// error naming the file, the layer, the stroke and the problem.
#pragma once

#include <string>
#include <vector>

#include "avatar/vdfes/build/character.hpp"
#include "avatar/vdfes/build/svg.hpp"
#include "common/result.hpp"

namespace toonface::vdfes {

struct Stroke {
  std::string component;
  std::string role;
  bool closed = false;
  // Head units in the view's image plane (x right, y up): the drawing's
  // box rectangle mapped onto the bounding box projected at the view.
  std::vector<Point2> points;
  std::string id;  // the SVG element's, for messages
};

struct SketchView {
  View view;
  std::string layer;  // its SVG layer's label
  std::vector<Stroke> strokes;

  const Stroke* find(const std::string& component, const std::string& role) const;
};

struct SketchSet {
  std::string name;
  std::vector<SketchView> views;  // in CharacterTemplate::views_of() order

  const SketchView* at(View view) const;
};

struct Sketches {
  CharacterTemplate character;
  std::vector<SketchSet> sets;  // in template order
};

// The projected bounding box at `view`: min and max of x and y over the 8
// corners, head units.
struct Rect2 {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
Rect2 projected_box(const CharacterTemplate& character, View view);

// One set's SVG, checked against the template. A layer is a view when its
// label is "lat=A lon=B" (degrees), and must then be one of the set's key
// views; a layer whose label starts with '#' is left out (a reference
// drawing); any other layer is an error. Each view holds one rectangle
// labelled "box" (axis-aligned after its transforms), and strokes labelled
// "component.role" for roles the template gives the component, a role's
// loop closed and not crossing itself, each drawn once per view. The
// neutral set draws every role where role_rule() requires it (a mirror
// partner's stroke counts for the side). Any thread.
Result<SketchSet> check_sketch_set(const CharacterTemplate& character, const ExpressionSet& set,
                                   const SvgDocument& svg, const std::string& origin);

// The template `folder`/template.json and every set's SVG beside it.
Result<Sketches> read_sketches(const std::string& folder);

// Whether the closed polyline crosses itself (two edges that are not
// neighbours intersect). O(n^2) in its points: sketches hold hundreds.
bool self_crossing(const std::vector<Point2>& loop);

}  // namespace toonface::vdfes
