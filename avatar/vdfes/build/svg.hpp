// The drawn strokes of an SVG file (an Inkscape drawing): every shape of
// every layer as a polyline in the document's user units, transforms
// applied, curves and arcs flattened. The VDFES builder reads its sketches
// with it (avatar/vdfes/build/sketch.hpp); it knows nothing of views or
// components.
//
// Why hand-written above pugixml: path data (SVG 1.1 section 8.3), its
// elliptical arcs (appendix F.6) and the transform attribute (section 7.6)
// are small, fully specified grammars, and no Debian 12 library parses
// them without also rendering (librsvg, cairo).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace toonface::vdfes {

struct Point2 {
  double x = 0, y = 0;
  bool operator==(const Point2&) const = default;
};

// One drawn shape. `label` is Inkscape's label (inkscape:label), else the
// element's id, else "" (a shape nobody named).
struct SvgShape {
  std::string element;  // "path", "rect", "circle", "ellipse", "line", "polyline", "polygon"
  std::string label;
  std::string id;
  bool closed = false;         // the outline returns to its start (Z, or a closed element)
  std::vector<Point2> points;  // user units, y down; a closed outline does not repeat its start
  // A path of several subpaths ("M ... M ...") is one shape per subpath,
  // each with the path's label.
};

// A layer: a <g inkscape:groupmode="layer"> at the top level of the
// document (sublayers are groups of their layer). Shapes outside any layer
// go to a layer with an empty label.
struct SvgLayer {
  std::string label;  // inkscape:label, else id
  std::vector<SvgShape> shapes;
};

struct SvgDocument {
  std::vector<SvgLayer> layers;
};

// Curves are flattened so that no point of the curve is farther than this
// from the polyline, in user units after the transforms.
inline constexpr double kSvgFlatness = 0.05;

// Reads `text` (the contents of `origin`). Every problem is one error
// "ORIGIN: layer 'L': path 'P': problem" naming as much as is known: not
// XML, not an SVG, bad path data (the offending command), a bad transform,
// a bad number, a shape with fewer than 2 points. Hidden layers
// (style="display:none") are read like the others. Any thread.
Result<SvgDocument> parse_svg(const std::string& text, const std::string& origin);

// The file at `path` (at most 16 MB), then parse_svg.
Result<SvgDocument> read_svg(const std::string& path);

// Path data alone ("M 0 0 C ..."), flattened: one polyline per subpath,
// with whether it was closed. For tests and tools. Any thread.
struct Subpath {
  std::vector<Point2> points;
  bool closed = false;
};
Result<std::vector<Subpath>> parse_path_data(const std::string& d);

// A transform attribute ("translate(1 2) rotate(30)") as the 2x3 matrix
// [a c e; b d f] of SVG, in the order a, b, c, d, e, f.
Result<std::array<double, 6>> parse_transform(const std::string& text);

}  // namespace toonface::vdfes
