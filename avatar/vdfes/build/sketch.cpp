#include "avatar/vdfes/build/sketch.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "avatar/vdfes/view.hpp"

namespace toonface::vdfes {
namespace {

// "lat=A lon=B" with A, B in degrees; nullopt for any other label.
std::optional<View> view_of_label(const std::string& label) {
  const auto number_after = [&](const std::string& key, std::size_t from,
                                std::size_t& end) -> std::optional<double> {
    if (label.compare(from, key.size(), key) != 0) return std::nullopt;
    const char* first = label.data() + from + key.size();
    const char* last = label.data() + label.size();
    double v = 0;
    const auto [p, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || p == first) return std::nullopt;
    end = static_cast<std::size_t>(p - label.data());
    return v;
  };
  std::size_t end = 0;
  const auto lat = number_after("lat=", 0, end);
  if (!lat || end >= label.size() || label[end] != ' ') return std::nullopt;
  const auto lon = number_after("lon=", end + 1, end);
  if (!lon || end != label.size()) return std::nullopt;
  return View{*lat, *lon};
}

std::string view_name(View v) {
  const auto n = [](double d) {
    std::string s = std::to_string(d);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  };
  return "lat=" + n(v.latitude_deg) + " lon=" + n(v.longitude_deg);
}

bool segments_cross(Point2 a, Point2 b, Point2 c, Point2 d) {
  const auto orient = [](Point2 p, Point2 q, Point2 r) {
    return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
  };
  const double d1 = orient(c, d, a), d2 = orient(c, d, b);
  const double d3 = orient(a, b, c), d4 = orient(a, b, d);
  // Proper crossings only: strokes traced by hand touch themselves at
  // single points often enough (a closing point on the start) that a touch
  // is not a crossing.
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

}  // namespace

bool self_crossing(const std::vector<Point2>& loop) {
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // neighbours through the closing edge
      if (segments_cross(loop[i], loop[(i + 1) % n], loop[j], loop[(j + 1) % n])) return true;
    }
  return false;
}

const Stroke* SketchView::find(const std::string& component, const std::string& role) const {
  for (const Stroke& s : strokes)
    if (s.component == component && s.role == role) return &s;
  return nullptr;
}

const SketchView* SketchSet::at(View view) const {
  for (const SketchView& v : views)
    if (v.view == view) return &v;
  return nullptr;
}

Rect2 projected_box(const CharacterTemplate& character, View view) {
  Rect2 r{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int corner = 0; corner < 8; ++corner) {
    const Point3 p{(corner & 1) ? character.box_max[0] : character.box_min[0],
                   (corner & 2) ? character.box_max[1] : character.box_min[1],
                   (corner & 4) ? character.box_max[2] : character.box_min[2]};
    const Point3 q = to_view(p, view.latitude_deg, view.longitude_deg);
    r.x0 = std::min(r.x0, q.x);
    r.x1 = std::max(r.x1, q.x);
    r.y0 = std::min(r.y0, q.y);
    r.y1 = std::max(r.y1, q.y);
  }
  return r;
}

Result<SketchSet> check_sketch_set(const CharacterTemplate& character, const ExpressionSet& set,
                                   const SvgDocument& svg, const std::string& origin) {
  const std::vector<View> wanted = character.views_of(set);
  SketchSet out;
  out.name = set.name;
  for (const SvgLayer& layer : svg.layers) {
    if (!layer.label.empty() && layer.label.front() == '#') continue;
    const std::string where = origin + ": layer '" + layer.label + "'";
    const auto view = view_of_label(layer.label);
    if (!view) {
      if (layer.label.empty())
        return Error{origin + ": strokes outside any layer (put them in a view's layer)"};
      return Error{where +
                   ": not a view: label it 'lat=A lon=B' (degrees), or start the label "
                   "with '#' to leave the layer out"};
    }
    if (std::find(wanted.begin(), wanted.end(), *view) == wanted.end())
      return Error{where + ": not a key view of set '" + set.name + "' (" +
                   (set.every_view ? std::string("the grid's, longitudes >= 0 when symmetric")
                                   : std::string("front and side only")) +
                   ")"};
    if (out.at(*view)) return Error{where + ": the view is drawn twice"};

    // The box: where the projected bounding box is in this drawing.
    const SvgShape* box = nullptr;
    for (const SvgShape& s : layer.shapes)
      if (s.label == "box") {
        if (box) return Error{where + ": two rectangles labelled 'box'"};
        box = &s;
      }
    if (!box) return Error{where + ": no bounding-box rectangle (a rect labelled 'box')"};
    double bx0 = std::numeric_limits<double>::infinity(), by0 = bx0, bx1 = -bx0, by1 = -bx0;
    for (const Point2& p : box->points) {
      bx0 = std::min(bx0, p.x), bx1 = std::max(bx1, p.x);
      by0 = std::min(by0, p.y), by1 = std::max(by1, p.y);
    }
    const double tol = 1e-6 * std::max(bx1 - bx0, by1 - by0);
    const bool axis_aligned =
        box->closed && box->points.size() == 4 &&
        std::all_of(box->points.begin(), box->points.end(), [&](const Point2& p) {
          return (std::abs(p.x - bx0) <= tol || std::abs(p.x - bx1) <= tol) &&
                 (std::abs(p.y - by0) <= tol || std::abs(p.y - by1) <= tol);
        });
    if (!axis_aligned || bx1 - bx0 <= 0 || by1 - by0 <= 0)
      return Error{where + ": the 'box' is not an axis-aligned rectangle (rotated or skewed?)"};
    const Rect2 target = projected_box(character, *view);
    const auto to_head = [&](Point2 p) {  // SVG y runs down, head y up
      return Point2{target.x0 + (p.x - bx0) / (bx1 - bx0) * (target.x1 - target.x0),
                    target.y1 - (p.y - by0) / (by1 - by0) * (target.y1 - target.y0)};
    };

    SketchView v{*view, layer.label, {}};
    for (const SvgShape& s : layer.shapes) {
      if (&s == box) continue;
      const std::string stroke = where + ": " + s.element + " '" + s.label + "'";
      const std::size_t dot = s.label.find('.');
      if (dot == std::string::npos) return Error{stroke + ": not labelled 'component.role'"};
      Stroke st{s.label.substr(0, dot), s.label.substr(dot + 1), s.closed, {}, s.id};
      const Component* c = character.find(st.component);
      if (!c) {
        std::string all;
        for (const Component& k : character.components) all += (all.empty() ? "" : ", ") + k.name;
        return Error{stroke + ": unknown label: no component '" + st.component + "' (" + all + ")"};
      }
      if (std::find(c->roles.begin(), c->roles.end(), st.role) == c->roles.end()) {
        std::string all;
        for (const std::string& r : c->roles) all += (all.empty() ? "" : ", ") + r;
        return Error{stroke + ": unknown label: component '" + c->name + "' has no stroke '" +
                     st.role + "' (" + all + ")"};
      }
      if (!set.changes.empty() &&
          std::find(set.changes.begin(), set.changes.end(), c->name) == set.changes.end())
        return Error{stroke + ": set '" + set.name + "' changes only its own components"};
      if (v.find(st.component, st.role)) return Error{stroke + ": drawn twice in the view"};
      const RoleRule rule = *role_rule(st.role);
      if (rule.closed && !s.closed) {
        // An open path whose ends meet is a loop the artist did not close.
        const Point2 a = s.points.front(), b = s.points.back();
        if (std::hypot(a.x - b.x, a.y - b.y) > 1e-3 * std::max(bx1 - bx0, by1 - by0))
          return Error{stroke + ": a '" + st.role + "' is a closed loop (end the path with Z)"};
      }
      if (!rule.closed && s.closed)
        return Error{stroke + ": a '" + st.role + "' is an open curve, not a loop"};
      for (const Point2& p : s.points) st.points.push_back(to_head(p));
      if (rule.closed) {
        if (st.points.size() > 1 && std::hypot(st.points.front().x - st.points.back().x,
                                               st.points.front().y - st.points.back().y) < 1e-9)
          st.points.pop_back();
        if (st.points.size() < 3) return Error{stroke + ": a loop of fewer than 3 points"};
        if (self_crossing(st.points)) return Error{stroke + ": the loop crosses itself"};
        st.closed = true;
      }
      v.strokes.push_back(std::move(st));
    }
    out.views.push_back(std::move(v));
  }
  for (const View& w : wanted)
    if (!out.at(w))
      return Error{origin + ": missing view '" + view_name(w) + "' of set '" + set.name +
                   "' (a layer labelled so)"};
  std::sort(out.views.begin(), out.views.end(), [&](const SketchView& a, const SketchView& b) {
    return std::find(wanted.begin(), wanted.end(), a.view) <
           std::find(wanted.begin(), wanted.end(), b.view);
  });

  // What the base model is built from.
  if (set.name == "neutral") {
    const SketchView& front = *out.at({0, 0});
    const SketchView& side = *out.at({0, 90});
    for (const Component& c : character.components)
      for (const std::string& role : c.roles) {
        const RoleRule rule = *role_rule(role);
        const std::string what = origin + ": '" + c.name + "." + role + "' ";
        if (rule.at_front && !front.find(c.name, role))
          return Error{what + "is not drawn in the front view ('" + front.layer + "')"};
        if (rule.at_side && !side.find(c.name, role) &&
            !(c.mirror.size() && side.find(c.mirror, role)))
          return Error{what + "is not drawn in the side view ('" + side.layer + "')"};
      }
  }
  return out;
}

Result<Sketches> read_sketches(const std::string& folder) {
  namespace fs = std::filesystem;
  auto character = read_template((fs::path(folder) / "template.json").string());
  if (!character.ok()) return character.error();
  Sketches out{std::move(character).value(), {}};
  for (const ExpressionSet& set : out.character.sets) {
    const std::string path = (fs::path(folder) / set.svg).string();
    auto svg = read_svg(path);
    if (!svg.ok()) return svg.error();
    auto checked = check_sketch_set(out.character, set, *svg, path);
    if (!checked.ok()) return checked.error();
    out.sets.push_back(std::move(checked).value());
  }
  return out;
}

}  // namespace toonface::vdfes
