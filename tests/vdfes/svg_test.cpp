// The SVG reading of the VDFES sketches (avatar/vdfes/build/svg.hpp): path
// data with every command, arcs, transforms, elements and layers.
#include "avatar/vdfes/build/svg.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace toonface::vdfes {
namespace {

std::vector<Subpath> path(const std::string& d) {
  auto p = parse_path_data(d);
  EXPECT_TRUE(p.ok()) << d << ": " << (p.ok() ? "" : p.error().message);
  return p.ok() ? *p : std::vector<Subpath>{};
}

void expect_near(Point2 p, double x, double y, double tol = 1e-9) {
  EXPECT_NEAR(p.x, x, tol);
  EXPECT_NEAR(p.y, y, tol);
}

double max_radius_error(const std::vector<Point2>& points, Point2 centre, double r) {
  double worst = 0;
  for (const Point2& p : points)
    worst = std::max(worst, std::abs(std::hypot(p.x - centre.x, p.y - centre.y) - r));
  return worst;
}

TEST(SvgPath, LinesInEveryFormAbsoluteAndRelative) {
  const auto p = path("M 1 2 L 3 2 H 5 V 4 l -1 1 h -2 v -1 z");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_TRUE(p[0].closed);
  const std::vector<Point2> want{{1, 2}, {3, 2}, {5, 2}, {5, 4}, {4, 5}, {2, 5}, {2, 4}};
  EXPECT_EQ(p[0].points, want);
}

TEST(SvgPath, ImplicitRepeatsCompactNumbersAndSeveralSubpaths) {
  // After M the pairs are L's; "1-2" and ".5.5" are two numbers each.
  const auto p = path("M0,0 10,0 10-10 m 5 5 .5.5 1e1,0");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].points, (std::vector<Point2>{{0, 0}, {10, 0}, {10, -10}}));
  EXPECT_EQ(p[1].points, (std::vector<Point2>{{15, -5}, {15.5, -4.5}, {25.5, -4.5}}));
  EXPECT_FALSE(p[1].closed);
}

TEST(SvgPath, CubicsAndQuadraticsAreFlattenedOnTheCurve) {
  // A cubic whose control polygon is symmetric: its midpoint is known.
  const auto c = path("M 0 0 C 0 10 10 10 10 0");
  ASSERT_EQ(c.size(), 1u);
  ASSERT_GT(c[0].points.size(), 8u);
  expect_near(c[0].points.front(), 0, 0);
  expect_near(c[0].points.back(), 10, 0);
  double top = 0;
  for (const Point2& q : c[0].points) top = std::max(top, q.y);
  EXPECT_NEAR(top, 7.5, kSvgFlatness);  // B(1/2) = (5, 7.5)
  // S reflects the previous control point: a smooth S-curve ends where told.
  const auto s = path("M 0 0 C 0 10 10 10 10 0 S 20 -10 20 0");
  expect_near(s[0].points.back(), 20, 0);
  double bottom = 0;
  for (const Point2& q : s[0].points) bottom = std::min(bottom, q.y);
  EXPECT_NEAR(bottom, -7.5, kSvgFlatness);
  // Q and T: a parabola's apex is half its control point's height.
  const auto q = path("M 0 0 Q 5 10 10 0 t 10 0");
  double high = 0, low = 0;
  for (const Point2& r : q[0].points) high = std::max(high, r.y), low = std::min(low, r.y);
  EXPECT_NEAR(high, 5, kSvgFlatness);
  EXPECT_NEAR(low, -5, kSvgFlatness);
  expect_near(q[0].points.back(), 20, 0);
}

TEST(SvgPath, ArcsFollowTheirEllipseWithTheRightFlags) {
  // Two half circles of radius 5 about (5, 0): a whole circle.
  const auto circle = path("M 0 0 A 5 5 0 0 1 10 0 A 5 5 0 0 1 0 0 Z");
  ASSERT_EQ(circle.size(), 1u);
  EXPECT_LT(max_radius_error(circle[0].points, {5, 0}, 5), 0.01);
  // The sweep flag chooses the side: sweep 1 from (0,0) to (10,0) passes
  // y < 0 (SVG's y runs down, sweep 1 is clockwise on screen).
  double lowest = 0, highest = 0;
  const auto clockwise = path("M 0 0 A 5 5 0 0 1 10 0");
  const auto counter = path("M 0 0 a 5 5 0 0 0 10 0");
  for (const Point2& p : clockwise[0].points) lowest = std::min(lowest, p.y);
  for (const Point2& p : counter[0].points) highest = std::max(highest, p.y);
  EXPECT_NEAR(lowest, -5, 0.01);
  EXPECT_NEAR(highest, 5, 0.01);
  // The large-arc flag: of the four arcs of radius 10 between these points,
  // large with sweep 1 is the one about the centre (0, -2 x 8.66) that goes
  // round through y = -27.32 and the circle's widest points.
  const double h = 10 * std::cos(std::numbers::pi / 6);
  const std::string d = "M -5 " + std::to_string(-h) + " A 10 10 0 1 1 5 " + std::to_string(-h);
  const auto large = path(d);
  double off = 0, span = 0, top = 0;
  for (const Point2& p : large[0].points) {
    off = std::max(off, std::abs(std::hypot(p.x, p.y + 2 * h) - 10));
    span = std::max(span, std::abs(p.x));
    top = std::min(top, p.y);
  }
  EXPECT_LT(off, 0.01);
  EXPECT_NEAR(span, 10, kSvgFlatness);
  EXPECT_NEAR(top, -2 * h - 10, 0.01);
  // Radii too small are scaled up (F.6.6): a half circle through both ends.
  const auto small = path("M 0 0 A 1 1 0 0 1 10 0");
  EXPECT_LT(max_radius_error(small[0].points, {5, 0}, 5), 0.01);
  // A rotated ellipse (radii 10 and 5, turned 30 deg about the origin) as
  // two half arcs: every point satisfies its equation.
  const double c30 = std::cos(std::numbers::pi / 6), s30 = std::sin(std::numbers::pi / 6);
  const std::string a = std::to_string(10 * c30) + " " + std::to_string(10 * s30);
  const std::string b = std::to_string(-10 * c30) + " " + std::to_string(-10 * s30);
  const auto rot = path("M " + a + " A 10 5 30 0 1 " + b + " A 10 5 30 0 1 " + a);
  ASSERT_EQ(rot.size(), 1u);
  double worst = 0;
  for (const Point2& p : rot[0].points) {
    const double u = (p.x * c30 + p.y * s30) / 10, v = (-p.x * s30 + p.y * c30) / 5;
    worst = std::max(worst, std::abs(std::sqrt(u * u + v * v) - 1));
  }
  EXPECT_LT(worst, 0.002);
  EXPECT_GT(rot[0].points.size(), 16u);
}

TEST(SvgPath, BadDataNamesWhereAndWhat) {
  const auto expect_error = [](const std::string& d, const std::string& part) {
    const auto p = parse_path_data(d);
    ASSERT_FALSE(p.ok()) << d;
    EXPECT_NE(p.error().message.find(part), std::string::npos) << p.error().message;
  };
  expect_error("L 1 1", "expected M first");
  expect_error("M 0 0 X 1 1", "unknown command 'X'");
  expect_error("M 0 0 L 1", "expected a point after 'L'");
  expect_error("M 0 0 C 1 1 2 2", "expected an end point after 'C'");
  expect_error("M 0 0 A 5 5 0 2 1 10 0", "large-arc flag");
  expect_error("M 0 0 L 1 1 Z 4", "a number after Z");
  expect_error("M 0 0", "draws nothing");
  expect_error("M 0 0 L 1e999 0", "expected a point");
  expect_error("M 0 0 L 1 1 L 2 2 L 3 ,", "at character 24: expected a point after 'L'");
}

TEST(SvgTransform, EveryKindAndTheirOrder) {
  const auto t = [](const std::string& text) {
    auto m = parse_transform(text);
    EXPECT_TRUE(m.ok()) << text << ": " << (m.ok() ? "" : m.error().message);
    return m.ok() ? *m : std::array<double, 6>{};
  };
  const auto at = [](const std::array<double, 6>& m, Point2 p) {
    return Point2{m[0] * p.x + m[2] * p.y + m[4], m[1] * p.x + m[3] * p.y + m[5]};
  };
  expect_near(at(t("translate(3 4)"), {1, 1}), 4, 5);
  expect_near(at(t("translate(3)"), {1, 1}), 4, 1);
  expect_near(at(t("scale(2)"), {1, 1}), 2, 2);
  expect_near(at(t("scale(2,3)"), {1, 1}), 2, 3);
  expect_near(at(t("rotate(90)"), {1, 0}), 0, 1);
  expect_near(at(t("rotate(90 1 1)"), {2, 1}), 1, 2);
  expect_near(at(t("skewX(45)"), {0, 1}), 1, 1);
  expect_near(at(t("skewY(45)"), {1, 0}), 1, 1);
  expect_near(at(t("matrix(1 0 0 1 5 6)"), {0, 0}), 5, 6);
  // A list applies right to left: scale first, then translate.
  expect_near(at(t("translate(10,0) scale(2)"), {1, 1}), 12, 2);
  expect_near(at(t("scale(2) translate(10,0)"), {1, 1}), 22, 2);
  for (const char* bad :
       {"shear(1)", "translate(1 2 3)", "rotate(1 2)", "scale()", "matrix(1 2)", "translate(1"})
    EXPECT_FALSE(parse_transform(bad).ok()) << bad;
}

const char* kInkscapeDrawing = R"svg(<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
     xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd" width="200" height="100">
  <sodipodi:namedview id="view"/>
  <defs><path id="unused" d="M 0 0 L 5 5"/></defs>
  <g inkscape:groupmode="layer" inkscape:label="lat=0 lon=0" id="layer1" transform="translate(100,0)">
    <rect inkscape:label="box" x="0" y="0" width="50" height="40"/>
    <g transform="scale(2)">
      <circle inkscape:label="eye_l.outline" cx="10" cy="10" r="5"/>
      <g inkscape:groupmode="layer" inkscape:label="sublayer">
        <ellipse id="eye_r.outline" cx="20" cy="10" rx="4" ry="2"/>
      </g>
    </g>
    <line inkscape:label="mouth.curve" x1="0" y1="30" x2="10px" y2="30"/>
    <polygon inkscape:label="p" points="0,0 10,0 10,10"/>
    <polyline inkscape:label="q" points="0 0 1 1 2 0"/>
    <text>not a stroke</text>
  </g>
  <g inkscape:groupmode="layer" inkscape:label="#reference" style="display:none">
    <path d="M 0 0 L 1 1 M 5 5 L 6 6"/>
  </g>
</svg>)svg";

TEST(SvgDocument, LayersShapesLabelsAndNestedTransforms) {
  auto doc = parse_svg(kInkscapeDrawing, "drawing.svg");
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  ASSERT_EQ(doc->layers.size(), 2u);
  const SvgLayer& front = doc->layers[0];
  EXPECT_EQ(front.label, "lat=0 lon=0");
  ASSERT_EQ(front.shapes.size(), 6u);
  EXPECT_EQ(front.shapes[0].label, "box");
  EXPECT_TRUE(front.shapes[0].closed);
  EXPECT_EQ(front.shapes[0].points,
            (std::vector<Point2>{{100, 0}, {150, 0}, {150, 40}, {100, 40}}));
  // The circle under translate(100,0) scale(2): centre (120, 20), radius 10.
  EXPECT_EQ(front.shapes[1].label, "eye_l.outline");
  EXPECT_TRUE(front.shapes[1].closed);
  EXPECT_LT(max_radius_error(front.shapes[1].points, {120, 20}, 10), 0.01);
  // A sublayer is a group of its layer; a shape without a label goes by id.
  EXPECT_EQ(front.shapes[2].label, "eye_r.outline");
  EXPECT_EQ(front.shapes[3].points, (std::vector<Point2>{{100, 30}, {110, 30}}));
  EXPECT_FALSE(front.shapes[3].closed);
  EXPECT_TRUE(front.shapes[4].closed);
  EXPECT_FALSE(front.shapes[5].closed);
  // The hidden reference layer is read (the sketch reader leaves '#' out),
  // one shape per subpath.
  EXPECT_EQ(doc->layers[1].label, "#reference");
  EXPECT_EQ(doc->layers[1].shapes.size(), 2u);
}

TEST(SvgDocument, MalformedFilesAreOneLineNamingLayerAndShape) {
  const auto error_of = [](const std::string& body) {
    const std::string text =
        R"svg(<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape">)svg" +
        body + "</svg>";
    auto doc = parse_svg(text, "f.svg");
    EXPECT_FALSE(doc.ok()) << body;
    return doc.ok() ? std::string() : doc.error().message;
  };
  EXPECT_NE(
      error_of(
          R"svg(<g inkscape:groupmode="layer" inkscape:label="L"><path inkscape:label="a.b" d="M 0 0 Q 1"/></g>)svg")
          .find("f.svg: layer 'L': path 'a.b': bad path data at character"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          R"svg(<g inkscape:groupmode="layer" inkscape:label="L"><rect inkscape:label="box" width="0" height="5"/></g>)svg")
          .find("f.svg: layer 'L': rect 'box': width and height must be positive"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          R"svg(<g inkscape:groupmode="layer" inkscape:label="L" transform="spin(3)"><path d="M 0 0 L 1 1"/></g>)svg")
          .find("transform: 'spin': not a transform"),
      std::string::npos);
  EXPECT_NE(
      error_of(R"svg(<g inkscape:groupmode="layer" inkscape:label="L"><use href="#x"/></g>)svg")
          .find("a clone (<use>) is not read"),
      std::string::npos);
  EXPECT_NE(error_of(R"svg(<circle inkscape:label="c" r="abc"/>)svg").find("circle 'c': r = 'abc'"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"svg(<path id="p" d="M 0 0 L 0 0"/>)svg").find("fewer than 2 distinct points"),
      std::string::npos);
  auto not_xml = parse_svg("<svg><g></svg>", "broken.svg");
  ASSERT_FALSE(not_xml.ok());
  EXPECT_EQ(not_xml.error().message.rfind("broken.svg: not XML (", 0), 0u)
      << not_xml.error().message;
  auto not_svg = parse_svg("<html/>", "page.svg");
  ASSERT_FALSE(not_svg.ok());
  EXPECT_EQ(not_svg.error().message, "page.svg: not an SVG document");
  for (const auto* m : {&not_xml, &not_svg})
    EXPECT_EQ(m->error().message.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace toonface::vdfes
