#include "avatar/vdfes/build/svg.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <pugixml.hpp>
#include <string_view>

#include "common/file_read.hpp"

namespace toonface::vdfes {
namespace {

using Matrix = std::array<double, 6>;  // a b c d e f: x' = a x + c y + e, y' = b x + d y + f

constexpr Matrix kIdentity{1, 0, 0, 1, 0, 0};

Matrix multiply(const Matrix& m, const Matrix& n) {  // m after n
  return {m[0] * n[0] + m[2] * n[1],        m[1] * n[0] + m[3] * n[1],
          m[0] * n[2] + m[2] * n[3],        m[1] * n[2] + m[3] * n[3],
          m[0] * n[4] + m[2] * n[5] + m[4], m[1] * n[4] + m[3] * n[5] + m[5]};
}

Point2 apply(const Matrix& m, Point2 p) {
  return {m[0] * p.x + m[2] * p.y + m[4], m[1] * p.x + m[3] * p.y + m[5]};
}

// A subpath as cubic segments (lines, quadratics and arcs become cubics, so
// one flattener serves all and a transform is applied to control points:
// Bezier curves are affine-invariant).
struct CubicPath {
  Point2 start;
  std::vector<std::array<Point2, 3>> segments;  // control 1, control 2, end
  bool closed = false;
};

Point2 lerp(Point2 a, Point2 b, double t) {
  return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t};
}

double distance_to_line(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len = std::hypot(dx, dy);
  if (len < 1e-12) return std::hypot(p.x - a.x, p.y - a.y);
  return std::abs((p.x - a.x) * dy - (p.y - a.y) * dx) / len;
}

// Adaptive subdivision: a cubic whose control points lie within the
// flatness of its chord is its chord (then the curve does too: it lies in
// the control points' convex hull).
void flatten_cubic(Point2 p0, Point2 p1, Point2 p2, Point2 p3, int depth,
                   std::vector<Point2>& out) {
  if (depth >= 16 ||
      std::max(distance_to_line(p1, p0, p3), distance_to_line(p2, p0, p3)) <= kSvgFlatness) {
    out.push_back(p3);
    return;
  }
  const Point2 a = lerp(p0, p1, 0.5), b = lerp(p1, p2, 0.5), c = lerp(p2, p3, 0.5);
  const Point2 d = lerp(a, b, 0.5), e = lerp(b, c, 0.5), m = lerp(d, e, 0.5);
  flatten_cubic(p0, a, d, m, depth + 1, out);
  flatten_cubic(m, e, c, p3, depth + 1, out);
}

Subpath flatten(const CubicPath& path, const Matrix& m) {
  Subpath out;
  out.closed = path.closed;
  Point2 at = apply(m, path.start);
  out.points.push_back(at);
  for (const auto& s : path.segments) {
    const Point2 c1 = apply(m, s[0]), c2 = apply(m, s[1]), end = apply(m, s[2]);
    flatten_cubic(at, c1, c2, end, 0, out.points);
    at = end;
  }
  // Repeated points (a zero-length segment, a closing point on the start)
  // say nothing and would make zero-length edges downstream.
  std::vector<Point2> kept;
  for (const Point2& p : out.points)
    if (kept.empty() || std::hypot(p.x - kept.back().x, p.y - kept.back().y) > 1e-9)
      kept.push_back(p);
  if (out.closed && kept.size() > 1 &&
      std::hypot(kept.front().x - kept.back().x, kept.front().y - kept.back().y) <= 1e-9)
    kept.pop_back();
  out.points = std::move(kept);
  return out;
}

std::array<Point2, 3> line_segment(Point2 a, Point2 b) {
  return {lerp(a, b, 1.0 / 3), lerp(a, b, 2.0 / 3), b};
}

// SVG 1.1 F.6.5: the endpoint parameterisation to the centre one, then
// pieces of at most 90 degrees, each a cubic (k = 4/3 tan(theta/4)).
void arc_segments(Point2 from, double rx, double ry, double phi_deg, bool large, bool sweep,
                  Point2 to, std::vector<std::array<Point2, 3>>& out) {
  if (std::hypot(to.x - from.x, to.y - from.y) < 1e-12) return;  // F.6.2: omitted
  rx = std::abs(rx);
  ry = std::abs(ry);
  if (rx < 1e-12 || ry < 1e-12) {  // F.6.2: a straight line
    out.push_back(line_segment(from, to));
    return;
  }
  const double phi = phi_deg * std::numbers::pi / 180;
  const double cp = std::cos(phi), sp = std::sin(phi);
  const double dx = (from.x - to.x) / 2, dy = (from.y - to.y) / 2;
  const double x1 = cp * dx + sp * dy, y1 = -sp * dx + cp * dy;
  // F.6.6: radii too small for the endpoints are scaled up.
  const double lambda = (x1 * x1) / (rx * rx) + (y1 * y1) / (ry * ry);
  if (lambda > 1) {
    rx *= std::sqrt(lambda);
    ry *= std::sqrt(lambda);
  }
  const double num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1;
  const double den = rx * rx * y1 * y1 + ry * ry * x1 * x1;
  double coef = std::sqrt(std::max(0.0, num / den));
  if (large == sweep) coef = -coef;
  const double cx1 = coef * rx * y1 / ry, cy1 = -coef * ry * x1 / rx;
  const double cx = cp * cx1 - sp * cy1 + (from.x + to.x) / 2;
  const double cy = sp * cx1 + cp * cy1 + (from.y + to.y) / 2;
  const auto angle = [](double ux, double uy, double vx, double vy) {
    return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy);
  };
  const double theta1 = angle(1, 0, (x1 - cx1) / rx, (y1 - cy1) / ry);
  double delta = angle((x1 - cx1) / rx, (y1 - cy1) / ry, (-x1 - cx1) / rx, (-y1 - cy1) / ry);
  if (!sweep && delta > 0) delta -= 2 * std::numbers::pi;
  if (sweep && delta < 0) delta += 2 * std::numbers::pi;
  const int pieces =
      std::max(1, static_cast<int>(std::ceil(std::abs(delta) / (std::numbers::pi / 2) - 1e-9)));
  const double step = delta / pieces;
  const double k = 4.0 / 3.0 * std::tan(step / 4);
  const auto on = [&](double t) {  // the point and the derivative direction at angle t
    const double ex = rx * std::cos(t), ey = ry * std::sin(t);
    return std::pair<Point2, Point2>{{cx + cp * ex - sp * ey, cy + sp * ex + cp * ey},
                                     {-cp * rx * std::sin(t) - sp * ry * std::cos(t),
                                      -sp * rx * std::sin(t) + cp * ry * std::cos(t)}};
  };
  for (int i = 0; i < pieces; ++i) {
    const double t0 = theta1 + step * i, t1 = t0 + step;
    const auto [p0, d0] = on(t0);
    auto [p1, d1] = on(t1);
    if (i == pieces - 1) p1 = to;  // exactly the end point
    out.push_back(
        {Point2{p0.x + k * d0.x, p0.y + k * d0.y}, Point2{p1.x - k * d1.x, p1.y - k * d1.y}, p1});
  }
}

// A cursor over path data or a list of numbers: whitespace and commas
// separate, a sign or a second decimal point starts a new number.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  void skip_separators() {
    while (pos_ < text_.size() &&
           (std::isspace(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == ','))
      ++pos_;
  }
  bool at_end() {
    skip_separators();
    return pos_ >= text_.size();
  }
  std::size_t position() const { return pos_; }
  char peek() {
    skip_separators();
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }
  char take() { return text_[pos_++]; }
  bool number_next() {
    const char c = peek();
    return c == '+' || c == '-' || c == '.' || std::isdigit(static_cast<unsigned char>(c));
  }
  std::optional<double> number() {
    skip_separators();
    const std::size_t start = pos_;
    std::size_t i = pos_;
    if (i < text_.size() && (text_[i] == '+' || text_[i] == '-')) ++i;
    bool digits = false, dot = false;
    while (i < text_.size()) {
      const char c = text_[i];
      if (std::isdigit(static_cast<unsigned char>(c))) {
        digits = true;
      } else if (c == '.' && !dot) {
        dot = true;
      } else {
        break;
      }
      ++i;
    }
    if (!digits) return std::nullopt;
    if (i < text_.size() && (text_[i] == 'e' || text_[i] == 'E')) {
      std::size_t j = i + 1;
      if (j < text_.size() && (text_[j] == '+' || text_[j] == '-')) ++j;
      if (j < text_.size() && std::isdigit(static_cast<unsigned char>(text_[j]))) {
        i = j;
        while (i < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i]))) ++i;
      }
    }
    // from_chars takes no leading '+'.
    const std::size_t from = text_[start] == '+' ? start + 1 : start;
    double value = 0;
    const auto [end, ec] = std::from_chars(text_.data() + from, text_.data() + i, value);
    if (ec != std::errc() || end != text_.data() + i || !std::isfinite(value)) return std::nullopt;
    pos_ = i;
    return value;
  }
  // An arc flag: one '0' or '1', which may run into the next number.
  std::optional<bool> flag() {
    skip_separators();
    if (pos_ < text_.size() && (text_[pos_] == '0' || text_[pos_] == '1'))
      return text_[pos_++] == '1';
    return std::nullopt;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

Result<std::vector<CubicPath>> parse_path(const std::string& d) {
  Scanner s(d);
  std::vector<CubicPath> paths;
  Point2 at, start;
  Point2 last_control;  // for S/T: the previous segment's second control point
  char previous = ' ';
  char command = ' ';
  bool after_close = false;  // a drawing command after Z starts a subpath at Z's point
  const auto fail = [&](const std::string& what) {
    return Error{"bad path data at character " + std::to_string(s.position() + 1) + ": " + what};
  };
  // S and T: the previous segment's control point reflected about the
  // current point when that segment was of the same family, else the point.
  const auto reflected = [&](char a, char b) {
    return previous == a || previous == b
               ? Point2{2 * at.x - last_control.x, 2 * at.y - last_control.y}
               : at;
  };
  const auto current = [&]() -> CubicPath& {
    if (after_close) paths.push_back(CubicPath{at, {}, false}), after_close = false;
    return paths.back();
  };
  while (!s.at_end()) {
    if (std::isalpha(static_cast<unsigned char>(s.peek()))) {
      command = s.take();
      if (std::string_view("MmLlHhVvCcSsQqTtAaZz").find(command) == std::string_view::npos)
        return fail(std::string("unknown command '") + command + "'");
    } else if (command == ' ') {
      return fail("expected a command (M) first");
    } else if (command == 'Z' || command == 'z') {
      return fail("a number after Z");
    }
    // Implicit repetition: a number where a command is expected repeats
    // the last one (M's repeats are L's).
    const bool relative = std::islower(static_cast<unsigned char>(command)) != 0;
    const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(command)));
    if (upper != 'M' && upper != 'Z' && paths.empty()) return fail("expected M first");
    const auto num = [&](const char* what) -> Result<double> {
      auto v = s.number();
      if (!v) return fail(std::string("expected ") + what + " after '" + command + "'");
      return *v;
    };
    const auto pt = [&](const char* what) -> Result<Point2> {
      auto x = num(what);
      if (!x.ok()) return x.error();
      auto y = num(what);
      if (!y.ok()) return y.error();
      return relative ? Point2{at.x + *x, at.y + *y} : Point2{*x, *y};
    };
    switch (upper) {
      case 'M': {
        auto p = pt("a point");
        if (!p.ok()) return p.error();
        at = start = *p;
        paths.push_back(CubicPath{at, {}, false});
        after_close = false;
        command = relative ? 'l' : 'L';
        last_control = at;
        previous = 'M';
        continue;
      }
      case 'Z': {
        if (paths.empty()) return fail("Z before M");
        if (!after_close) {
          paths.back().closed = true;
          if (std::hypot(at.x - start.x, at.y - start.y) > 1e-12)
            paths.back().segments.push_back(line_segment(at, start));
        }
        at = start;
        after_close = true;
        last_control = at;
        previous = 'Z';
        command = ' ';
        if (!s.at_end() && !std::isalpha(static_cast<unsigned char>(s.peek())))
          return fail("a number after Z");
        continue;
      }
      case 'L': {
        auto p = pt("a point");
        if (!p.ok()) return p.error();
        current().segments.push_back(line_segment(at, *p));
        at = *p;
        break;
      }
      case 'H':
      case 'V': {
        auto v = num("a coordinate");
        if (!v.ok()) return v.error();
        Point2 p = at;
        if (upper == 'H')
          p.x = relative ? at.x + *v : *v;
        else
          p.y = relative ? at.y + *v : *v;
        current().segments.push_back(line_segment(at, p));
        at = p;
        break;
      }
      case 'C':
      case 'S': {
        Point2 c1;
        if (upper == 'C') {
          auto p = pt("a control point");
          if (!p.ok()) return p.error();
          c1 = *p;
        } else {
          c1 = reflected('C', 'S');
        }
        auto c2 = pt("a control point");
        if (!c2.ok()) return c2.error();
        auto end = pt("an end point");
        if (!end.ok()) return end.error();
        current().segments.push_back({c1, *c2, *end});
        last_control = *c2;
        at = *end;
        previous = upper;
        continue;
      }
      case 'Q':
      case 'T': {
        Point2 q;
        if (upper == 'Q') {
          auto p = pt("a control point");
          if (!p.ok()) return p.error();
          q = *p;
        } else {
          q = reflected('Q', 'T');
        }
        auto end = pt("an end point");
        if (!end.ok()) return end.error();
        // The quadratic's cubic: controls 2/3 of the way to q.
        current().segments.push_back({lerp(at, q, 2.0 / 3), lerp(*end, q, 2.0 / 3), *end});
        last_control = q;
        at = *end;
        previous = upper;
        continue;
      }
      case 'A': {
        auto rx = num("a radius");
        if (!rx.ok()) return rx.error();
        auto ry = num("a radius");
        if (!ry.ok()) return ry.error();
        auto rotation = num("a rotation");
        if (!rotation.ok()) return rotation.error();
        const auto large = s.flag();
        if (!large) return fail("expected the large-arc flag (0 or 1) after 'A'");
        const auto sweep = s.flag();
        if (!sweep) return fail("expected the sweep flag (0 or 1) after 'A'");
        auto end = pt("an end point");
        if (!end.ok()) return end.error();
        arc_segments(at, *rx, *ry, *rotation, *large, *sweep, *end, current().segments);
        at = *end;
        break;
      }
      default:
        break;
    }
    previous = upper;
    last_control = at;
  }
  // A subpath of a lone moveto draws nothing.
  std::erase_if(paths, [](const CubicPath& p) { return p.segments.empty(); });
  if (paths.empty()) return Error{"the path data draws nothing"};
  return paths;
}

Result<std::vector<double>> numbers_in(std::string_view text, std::size_t at_least,
                                       std::size_t at_most) {
  Scanner s(text);
  std::vector<double> out;
  while (!s.at_end()) {
    auto v = s.number();
    if (!v) return Error{"expected a number at character " + std::to_string(s.position() + 1)};
    out.push_back(*v);
  }
  if (out.size() < at_least || out.size() > at_most)
    return Error{"expected " + std::to_string(at_least) +
                 (at_most > at_least ? " to " + std::to_string(at_most) : std::string()) +
                 " numbers, got " + std::to_string(out.size())};
  return out;
}

// A length attribute: a number, optionally "px" (other units would need the
// document's size; Inkscape writes user units).
Result<double> length_of(const pugi::xml_node& node, const char* name, double fallback) {
  const pugi::xml_attribute a = node.attribute(name);
  if (!a) return fallback;
  std::string text = a.value();
  if (text.size() > 2 && text.ends_with("px")) text.resize(text.size() - 2);
  Scanner s(text);
  const auto v = s.number();
  if (!v || !s.at_end())
    return Error{std::string(name) + " = '" + a.value() + "': expected a number (user units)"};
  return *v;
}

std::string label_of(const pugi::xml_node& node) {
  if (const auto a = node.attribute("inkscape:label")) return a.value();
  return node.attribute("id").value();
}

bool is_layer(const pugi::xml_node& node) {
  return std::string_view(node.name()) == "g" &&
         std::string_view(node.attribute("inkscape:groupmode").value()) == "layer";
}

// An ellipse as four quarter arcs.
CubicPath ellipse_path(double cx, double cy, double rx, double ry) {
  CubicPath p{{cx + rx, cy}, {}, true};
  Point2 at = p.start;
  for (const Point2 next :
       {Point2{cx, cy + ry}, Point2{cx - rx, cy}, Point2{cx, cy - ry}, Point2{cx + rx, cy}}) {
    arc_segments(at, rx, ry, 0, false, true, next, p.segments);
    at = next;
  }
  return p;
}

struct Reader {
  std::string origin;
  SvgDocument doc;

  std::string where(const std::string& layer, const pugi::xml_node& node) const {
    std::string w = origin + ": ";
    if (!layer.empty()) w += "layer '" + layer + "': ";
    if (node) {
      const std::string label = label_of(node);
      w += std::string(node.name()) + (label.empty() ? std::string() : " '" + label + "'") + ": ";
    }
    return w;
  }

  // The shapes `node` draws, in user units under `m`.
  Result<std::vector<CubicPath>> shapes_of(const pugi::xml_node& node) {
    const std::string_view name = node.name();
    if (name == "path") {
      const pugi::xml_attribute d = node.attribute("d");
      if (!d) return Error{"no path data (d)"};
      return parse_path(d.value());
    }
    if (name == "rect") {
      double v[4];
      const char* names[4] = {"x", "y", "width", "height"};
      for (int i = 0; i < 4; ++i) {
        auto l = length_of(node, names[i], 0);
        if (!l.ok()) return l.error();
        v[i] = *l;
      }
      if (v[2] <= 0 || v[3] <= 0) return Error{"width and height must be positive"};
      CubicPath p{{v[0], v[1]}, {}, true};
      const Point2 c[4] = {
          {v[0] + v[2], v[1]}, {v[0] + v[2], v[1] + v[3]}, {v[0], v[1] + v[3]}, {v[0], v[1]}};
      Point2 at = p.start;
      for (const Point2& q : c) p.segments.push_back(line_segment(at, q)), at = q;
      return std::vector<CubicPath>{p};
    }
    if (name == "circle" || name == "ellipse") {
      auto cx = length_of(node, "cx", 0);
      if (!cx.ok()) return cx.error();
      auto cy = length_of(node, "cy", 0);
      if (!cy.ok()) return cy.error();
      auto rx = length_of(node, name == "circle" ? "r" : "rx", 0);
      if (!rx.ok()) return rx.error();
      auto ry = length_of(node, name == "circle" ? "r" : "ry", 0);
      if (!ry.ok()) return ry.error();
      if (*rx <= 0 || *ry <= 0) return Error{"the radius must be positive"};
      return std::vector<CubicPath>{ellipse_path(*cx, *cy, *rx, *ry)};
    }
    if (name == "line") {
      double v[4];
      const char* names[4] = {"x1", "y1", "x2", "y2"};
      for (int i = 0; i < 4; ++i) {
        auto l = length_of(node, names[i], 0);
        if (!l.ok()) return l.error();
        v[i] = *l;
      }
      return std::vector<CubicPath>{
          CubicPath{{v[0], v[1]}, {line_segment({v[0], v[1]}, {v[2], v[3]})}, false}};
    }
    // polyline, polygon
    auto n = numbers_in(node.attribute("points").value(), 4, 1u << 20);
    if (!n.ok()) return Error{"points: " + n.error().message};
    if (n->size() % 2 != 0) return Error{"points: an odd count of numbers"};
    CubicPath p{{(*n)[0], (*n)[1]}, {}, name == "polygon"};
    Point2 at = p.start;
    for (std::size_t i = 2; i + 1 < n->size(); i += 2) {
      const Point2 q{(*n)[i], (*n)[i + 1]};
      p.segments.push_back(line_segment(at, q));
      at = q;
    }
    if (p.closed) p.segments.push_back(line_segment(at, p.start));
    return std::vector<CubicPath>{p};
  }

  Status walk(const pugi::xml_node& parent, const Matrix& m, SvgLayer* layer) {
    for (const pugi::xml_node& node : parent.children()) {
      if (node.type() != pugi::node_element) continue;
      const std::string_view name = node.name();
      // Not drawn: definitions, metadata, Inkscape's view settings, text.
      if (name == "defs" || name == "metadata" || name == "sodipodi:namedview" || name == "title" ||
          name == "desc" || name == "clipPath" || name == "mask" || name == "symbol" ||
          name == "style" || name == "text" || name == "image")
        continue;
      Matrix here = m;
      if (const pugi::xml_attribute t = node.attribute("transform")) {
        auto parsed = parse_transform(t.value());
        if (!parsed.ok())
          return Error{where(layer ? layer->label : "", node) +
                       "transform: " + parsed.error().message};
        here = multiply(m, *parsed);
      }
      SvgLayer* into = layer;
      if (is_layer(node) && layer == nullptr) {
        doc.layers.push_back(SvgLayer{label_of(node), {}});
        into = &doc.layers.back();
      }
      const std::string layer_label = into ? into->label : "";
      if (name == "g" || name == "a" || name == "switch") {
        if (Status s = walk(node, here, into); !s.ok()) return s;
        continue;
      }
      if (name == "use")
        return Error{where(layer_label, node) +
                     "a clone (<use>) is not read: unlink it (Edit > Clone > Unlink Clone)"};
      if (name != "path" && name != "rect" && name != "circle" && name != "ellipse" &&
          name != "line" && name != "polyline" && name != "polygon")
        continue;  // an element that draws no stroke (foreign, unknown)
      auto shapes = shapes_of(node);
      if (!shapes.ok()) return Error{where(layer_label, node) + shapes.error().message};
      if (into == nullptr) {  // outside any layer
        if (doc.layers.empty() || !doc.layers.front().label.empty())
          doc.layers.insert(doc.layers.begin(), SvgLayer{});
        into = &doc.layers.front();
      }
      for (const CubicPath& c : *shapes) {
        Subpath flat = flatten(c, here);
        if (flat.points.size() < 2)
          return Error{where(layer_label, node) + "fewer than 2 distinct points"};
        into->shapes.push_back(SvgShape{std::string(name), label_of(node),
                                        node.attribute("id").value(), flat.closed,
                                        std::move(flat.points)});
      }
    }
    return Status::success();
  }
};

}  // namespace

Result<std::vector<Subpath>> parse_path_data(const std::string& d) {
  auto paths = parse_path(d);
  if (!paths.ok()) return paths.error();
  std::vector<Subpath> out;
  for (const CubicPath& p : *paths) out.push_back(flatten(p, kIdentity));
  return out;
}

Result<std::array<double, 6>> parse_transform(const std::string& text) {
  Matrix m = kIdentity;
  std::size_t pos = 0;
  const auto blank = [&](std::size_t i) {
    return std::isspace(static_cast<unsigned char>(text[i])) || text[i] == ',';
  };
  while (true) {
    while (pos < text.size() && blank(pos)) ++pos;
    if (pos >= text.size()) break;
    const std::size_t open = text.find('(', pos);
    const std::size_t close = open == std::string::npos ? open : text.find(')', open);
    if (close == std::string::npos) return Error{"'" + text + "': expected name(numbers)"};
    std::string name = text.substr(pos, open - pos);
    while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
    const std::string_view args(text.data() + open + 1, close - open - 1);
    const auto bounds = [&]() -> std::pair<std::size_t, std::size_t> {
      if (name == "matrix") return {6, 6};
      if (name == "translate" || name == "scale") return {1, 2};
      if (name == "rotate") return {1, 3};
      if (name == "skewX" || name == "skewY") return {1, 1};
      return {0, 0};
    }();
    if (bounds.first == 0) return Error{"'" + name + "': not a transform"};
    auto n = numbers_in(args, bounds.first, bounds.second);
    if (!n.ok() || (n->size() == 2 && name == "rotate"))
      return Error{name + "(" + std::string(args) +
                   "): " + (n.ok() ? std::string("expected 1 or 3 numbers") : n.error().message)};
    const auto& v = *n;
    const double rad = name == "matrix" ? 0 : v[0] * std::numbers::pi / 180;
    Matrix t = kIdentity;
    if (name == "matrix") {
      t = {v[0], v[1], v[2], v[3], v[4], v[5]};
    } else if (name == "translate") {
      t = {1, 0, 0, 1, v[0], v.size() > 1 ? v[1] : 0};
    } else if (name == "scale") {
      t = {v[0], 0, 0, v.size() > 1 ? v[1] : v[0], 0, 0};
    } else if (name == "rotate") {
      t = {std::cos(rad), std::sin(rad), -std::sin(rad), std::cos(rad), 0, 0};
      if (v.size() == 3)
        t = multiply(multiply(Matrix{1, 0, 0, 1, v[1], v[2]}, t), Matrix{1, 0, 0, 1, -v[1], -v[2]});
    } else if (name == "skewX") {
      t = {1, 0, std::tan(rad), 1, 0, 0};
    } else {
      t = {1, std::tan(rad), 0, 1, 0, 0};
    }
    m = multiply(m, t);  // the list applies right to left: the last is innermost
    pos = close + 1;
  }
  return m;
}

Result<SvgDocument> parse_svg(const std::string& text, const std::string& origin) {
  pugi::xml_document xml;
  const pugi::xml_parse_result parsed = xml.load_buffer(text.data(), text.size());
  if (!parsed)
    return Error{origin + ": not XML (" + parsed.description() + " at byte " +
                 std::to_string(parsed.offset) + ")"};
  const pugi::xml_node root = xml.document_element();
  if (std::string_view(root.name()) != "svg") return Error{origin + ": not an SVG document"};
  // walk() holds a pointer into the layer list only while inside a layer,
  // and the list grows only at the top level.
  Reader reader{origin, {}};
  if (Status s = reader.walk(root, kIdentity, nullptr); !s.ok()) return s.error();
  return std::move(reader.doc);
}

Result<SvgDocument> read_svg(const std::string& path) {
  auto text = read_regular_file(path, std::uintmax_t{16} << 20, "SVG file");
  if (!text.ok()) return text.error();
  return parse_svg(*text, path);
}

}  // namespace toonface::vdfes
