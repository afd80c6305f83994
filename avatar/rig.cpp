#include "avatar/rig.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "avatar/vdfes/model.hpp"
#include "common/json_file.hpp"
#include "common/json_reader.hpp"

namespace toonface::avatar {
namespace {

using Json = nlohmann::json;

using json_reader::check_keys;
using json_reader::fail;
using json_reader::field;
using json_reader::number;

double number_or(const Json& object, const char* key, double fallback, const std::string& where) {
  if (!object.contains(key)) return fallback;
  return number(object.at(key), where + ": " + key);
}

// A count or index: range-checked before it becomes an int (1e300 cast to
// int is undefined); the caller checks its own narrower range after.
int count(double v, const std::string& where) {
  if (!(std::abs(v) <= 1e6)) fail(where + ": out of range");
  return static_cast<int>(v);
}
int count_or(const Json& object, const char* key, int fallback, const std::string& where) {
  return count(number_or(object, key, fallback, where), where + ": " + key);
}

Vec2 vec2(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 2) fail(where + ": expected [x, y]");
  return {number(j[0], where), number(j[1], where)};
}

Vec3 vec3(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where + ": expected [x, y, z]");
  return {number(j[0], where), number(j[1], where), number(j[2], where)};
}

std::vector<Vec2> points(const Json& j, const std::string& where) {
  if (!j.is_array()) fail(where + ": expected a list of [x, y]");
  std::vector<Vec2> out;
  for (const auto& p : j) out.push_back(vec2(p, where));
  return out;
}

Rgba colour(const Json& j, const std::string& where) {
  if (!j.is_string()) fail(where + ": expected a colour \"#rrggbb\" or \"#rrggbbaa\"");
  const std::string s = j.get<std::string>();
  const bool ok_len = s.size() == 7 || s.size() == 9;
  if (!ok_len || s[0] != '#' ||
      s.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos)
    fail(where + ": bad colour '" + s + "' (expected #rrggbb or #rrggbbaa)");
  auto channel = [&](int i) { return std::stoi(s.substr(1 + 2 * i, 2), nullptr, 16) / 255.0f; };
  return {channel(0), channel(1), channel(2), s.size() == 9 ? channel(3) : 1.0f};
}

std::string str(const Json& j, const std::string& where) {
  if (!j.is_string()) fail(where + ": expected a string");
  return j.get<std::string>();
}

// --- Shapes -------------------------------------------------------------

enum class Mesh { kFan, kLadder, kEarClip };

struct Outline {
  std::vector<Vec2> points;
  Mesh mesh = Mesh::kEarClip;
  int stroke_from = 0;
  int stroke_to = -1;  // -1: all
  bool stroke_closed = true;
};

std::vector<Vec2> band_outline(const std::vector<Vec2>& upper, const std::vector<Vec2>& lower) {
  std::vector<Vec2> out(upper);
  out.insert(out.end(), lower.rbegin(), lower.rend());
  return out;
}

Outline ellipse_outline(const Json& spec, const std::string& where) {
  check_keys(spec, {"centre", "radii", "samples"}, where);
  const Vec2 c =
      spec.contains("centre") ? vec2(field(spec, "centre", where), where + ": centre") : Vec2{};
  if (!spec.contains("radii")) fail(where + ": missing 'radii'");
  const Vec2 r = vec2(field(spec, "radii", where), where + ": radii");
  if (r.x <= 0 || r.y <= 0) fail(where + ": bad mesh: radii must be positive");
  const int n =
      spec.contains("samples")
          ? count(number(field(spec, "samples", where), where + ": samples"), where + ": samples")
          : std::clamp(static_cast<int>(2 * std::numbers::pi * std::max(r.x, r.y) * 28), 12, 56);
  if (n < 8 || n > 512) fail(where + ": bad mesh: samples must be 8..512");
  Outline o;
  o.mesh = Mesh::kFan;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    o.points.push_back({c.x + r.x * std::cos(t), c.y + r.y * std::sin(t)});
  }
  return o;
}

Outline path_outline(const Json& spec, const std::string& where) {
  check_keys(spec, {"start", "curves", "samples_per_curve"}, where);
  if (!spec.contains("start") || !spec.contains("curves"))
    fail(where + ": needs 'start' and 'curves'");
  const int per = count_or(spec, "samples_per_curve", 8, where);
  if (per < 1 || per > 64) fail(where + ": samples_per_curve must be 1..64");
  Outline o;
  Vec2 p0 = vec2(field(spec, "start", where), where + ": start");
  o.points.push_back(p0);
  if (!field(spec, "curves", where).is_array()) fail(where + ": curves: expected a list");
  for (const auto& c : field(spec, "curves", where)) {
    if (!c.is_array() || c.size() != 6)
      fail(where + ": curves: each curve is [c1x, c1y, c2x, c2y, x, y]");
    const Vec2 c1{number(c[0], where), number(c[1], where)};
    const Vec2 c2{number(c[2], where), number(c[3], where)};
    const Vec2 p3{number(c[4], where), number(c[5], where)};
    for (int i = 1; i <= per; ++i) {
      const double t = static_cast<double>(i) / per, u = 1 - t;
      o.points.push_back(p0 * (u * u * u) + c1 * (3 * u * u * t) + c2 * (3 * u * t * t) +
                         p3 * (t * t * t));
    }
    p0 = p3;
  }
  // A closed path ends where it starts: drop the duplicate.
  if (o.points.size() > 1) {
    const Vec2 d = o.points.back() - o.points.front();
    if (std::abs(d.x) + std::abs(d.y) < 1e-9) o.points.pop_back();
  }
  return o;
}

Outline band_shape(const Json& spec, const std::string& where) {
  check_keys(spec, {"upper", "lower"}, where);
  if (!spec.contains("upper") || !spec.contains("lower"))
    fail(where + ": needs 'upper' and 'lower'");
  const auto upper = points(field(spec, "upper", where), where + ": upper");
  const auto lower = points(field(spec, "lower", where), where + ": lower");
  if (upper.size() != lower.size() || upper.size() < 2)
    fail(where + ": bad mesh: upper and lower need the same number (>= 2) of points");
  for (std::size_t i = 1; i < upper.size(); ++i) {
    if (upper[i].x <= upper[i - 1].x || lower[i].x <= lower[i - 1].x)
      fail(where + ": bad mesh: band curves must run left to right (x increasing)");
  }
  Outline o;
  o.mesh = Mesh::kLadder;
  o.points = band_outline(upper, lower);
  return o;
}

// Skin-coloured lid over an eye of eye_radii: at open 1 only a rim above the
// eye, at 0 it covers it. The stroke is the lash line along the lid's edge.
Outline eyelid_outline(const Json& spec, const std::string& where) {
  check_keys(spec, {"eye_radii", "margin", "open", "samples"}, where);
  if (!spec.contains("eye_radii")) fail(where + ": missing 'eye_radii'");
  const Vec2 r = vec2(field(spec, "eye_radii", where), where + ": eye_radii");
  if (r.x <= 0 || r.y <= 0) fail(where + ": bad mesh: eye_radii must be positive");
  const double margin = number_or(spec, "margin", 0.045, where);
  const double open = std::clamp(number_or(spec, "open", 1, where), 0.0, 1.0);
  const int n = count_or(spec, "samples", 17, where);
  if (n < 5 || n > 256) fail(where + ": bad mesh: samples must be 5..256");
  const double rx = r.x + margin, ry = r.y + margin;
  const double edge = 2 * open - 1;
  auto cap = [&](double x) { return ry * std::sqrt(std::max(0.0, 1 - (x / rx) * (x / rx))); };
  auto lower = [&](double x) {
    if (std::abs(x) >= r.x) return cap(x) * open;
    return std::min(cap(x), edge * r.y * std::sqrt(1 - (x / r.x) * (x / r.x)));
  };
  std::vector<Vec2> up, low;
  for (int i = 0; i < n; ++i) {
    const double x = -rx + 2 * rx * i / (n - 1);
    up.push_back({x, cap(x)});
    low.push_back({x, lower(x)});
  }
  Outline o;
  o.mesh = Mesh::kLadder;
  o.points = band_outline(up, low);
  // Lash line: the lower curve over the eye only (the outline runs it right
  // to left), independent of `open` so blendshape keys agree.
  const int total = 2 * n;
  o.stroke_from = n;
  while (o.stroke_from < total && o.points[o.stroke_from].x > r.x + 1e-9) ++o.stroke_from;
  o.stroke_to = o.stroke_from;
  while (o.stroke_to < total && o.points[o.stroke_to].x >= -r.x - 1e-9) ++o.stroke_to;
  o.stroke_closed = false;
  return o;
}

// Mouth interior between two lip curves; at open 0 and smile 0 it has no
// area and its stroke alone draws the closed mouth's line.
Outline mouth_outline(const Json& spec, const std::string& where) {
  check_keys(
      spec,
      {"half_width", "max_open", "corner_lift", "smile_lift", "open", "smile", "wide", "samples"},
      where);
  const double half_width0 = number_or(spec, "half_width", 0.21, where);
  const double max_open = number_or(spec, "max_open", 0.3, where);
  const double rest_lift = number_or(spec, "corner_lift", 0.02, where);
  const double smile_lift = number_or(spec, "smile_lift", 0.08, where);
  const double open = number_or(spec, "open", 0, where);
  const double smile = number_or(spec, "smile", 0, where);
  const double wide = number_or(spec, "wide", 0, where);
  const int n = count_or(spec, "samples", 24, where);
  if (half_width0 <= 0 || n < 4 || n > 256)
    fail(where + ": bad mesh: half_width must be positive and samples 4..256");
  const double half_width = half_width0 * (1 + 0.15 * smile - 0.2 * open + 0.3 * wide);
  const double corner = rest_lift + smile_lift * smile;
  const double centre = -0.02 * smile;
  auto upper = [&](double x) {
    const double u = x / half_width;
    return centre + (corner - centre) * u * u;
  };
  auto lower = [&](double x) {
    const double u = x / half_width;
    const double gap = std::max(0.0, 1 - u * u);
    return upper(x) - max_open * open * std::pow(gap, 0.7) - 0.06 * smile * gap;
  };
  std::vector<Vec2> up, low;
  for (int i = 0; i < n; ++i) {
    const double x = -half_width + 2 * half_width * i / (n - 1);
    up.push_back({x, upper(x)});
    low.push_back({x, lower(x)});
  }
  Outline o;
  o.mesh = Mesh::kLadder;
  o.points = band_outline(up, low);
  return o;
}

Outline make_outline(const Json& shape, const std::string& where) {
  if (!shape.is_object() || shape.size() != 1)
    fail(where +
         ": a shape is one of {\"ellipse\"|\"polygon\"|\"path\"|\"band\"|\"eyelid\"|"
         "\"mouth\": ...}");
  const std::string kind = shape.begin().key();
  // Any generated shape may be tilted: turned counter-clockwise about the
  // part's origin (tilted eyes). Its key and view shapes inherit the tilt.
  Json spec = shape.begin().value();
  double tilt_deg = 0;
  if (spec.is_object() && spec.contains("tilt_deg")) {
    tilt_deg = number_or(spec, "tilt_deg", 0, where + " " + kind);
    if (std::abs(tilt_deg) > 90) fail(where + " " + kind + ": tilt_deg must be within -90..90");
    spec.erase("tilt_deg");
  }
  const std::string w = where + " " + kind;
  Outline o;
  if (kind == "ellipse") {
    o = ellipse_outline(spec, w);
  } else if (kind == "polygon") {
    o.points = points(spec, w);
  } else if (kind == "path") {
    o = path_outline(spec, w);
  } else if (kind == "band") {
    o = band_shape(spec, w);
  } else if (kind == "eyelid") {
    o = eyelid_outline(spec, w);
  } else if (kind == "mouth") {
    o = mouth_outline(spec, w);
  } else {
    fail(where + ": unknown shape '" + kind + "'");
  }
  if (o.points.size() < 3) fail(w + ": bad mesh: fewer than 3 points");
  if (o.stroke_to < 0) o.stroke_to = static_cast<int>(o.points.size());
  if (tilt_deg != 0) {
    const double a = tilt_deg * std::numbers::pi / 180, c = std::cos(a), sn = std::sin(a);
    for (Vec2& p : o.points) p = {c * p.x - sn * p.y, sn * p.x + c * p.y};
  }
  return o;
}

bool is_convex(const std::vector<Vec2>& pts) {
  const std::size_t n = pts.size();
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = pts[i], b = pts[(i + 1) % n], c = pts[(i + 2) % n];
    const double cr = (b.x - a.x) * (c.y - b.y) - (b.y - a.y) * (c.x - b.x);
    if (std::abs(cr) < 1e-12) continue;
    const int s = cr > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto orient = [](Vec2 p, Vec2 q, Vec2 r) {
    return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
  };
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a),
               d4 = orient(c, d, b);
  return ((d1 > 1e-12 && d2 < -1e-12) || (d1 < -1e-12 && d2 > 1e-12)) &&
         ((d3 > 1e-12 && d4 < -1e-12) || (d3 < -1e-12 && d4 > 1e-12));
}

void triangulate(Part& part, Mesh mesh, const std::string& where) {
  const auto& pts = part.base;
  const int n = static_cast<int>(pts.size());
  part.convex = is_convex(pts);
  if (mesh == Mesh::kEarClip && part.convex) mesh = Mesh::kFan;
  auto& tris = part.triangles;
  auto& edges = part.aa_edges;
  tris.clear();
  edges.clear();
  switch (mesh) {
    case Mesh::kFan:
      // Every edge line of a convex outline has the whole outline inside,
      // so the first and last edges can share the free slots: they fix the
      // slivers at the fan's apex.
      for (int i = 1; i + 1 < n; ++i) {
        tris.insert(tris.end(), {0, i, i + 1});
        edges.push_back({i, i == 1 ? 0 : n - 1, i == 1 ? n - 1 : 0});
      }
      break;
    case Mesh::kLadder: {
      TOONFACE_CHECK(n % 2 == 0, "ladder outline needs an even vertex count");
      const int half = n / 2;
      for (int j = 0; j + 1 < half; ++j) {
        const int u0 = j, u1 = j + 1, l0 = n - 1 - j, l1 = n - 2 - j;
        const int end = j == 0 ? n - 1 : (j == half - 2 ? half - 1 : -1);
        const std::array<int, 3> e = {j, n - 2 - j, end};
        tris.insert(tris.end(), {u0, u1, l1});
        edges.push_back(e);
        tris.insert(tris.end(), {u0, l1, l0});
        edges.push_back(e);
      }
      break;
    }
    case Mesh::kEarClip: {
      for (int i = 0; i < n; ++i) {
        for (int k = i + 2; k < n; ++k) {
          if (i == 0 && k == n - 1) continue;
          if (segments_cross(pts[i], pts[(i + 1) % n], pts[k], pts[(k + 1) % n]))
            fail(where + ": bad mesh: the outline crosses itself (edges " + std::to_string(i) +
                 " and " + std::to_string(k) + ")");
        }
      }
      tris = triangulate_ear_clip(pts);
      double area = 0;
      for (std::size_t k = 0; k + 2 < tris.size(); k += 3) {
        const Vec2 t[3] = {pts[tris[k]], pts[tris[k + 1]], pts[tris[k + 2]]};
        area += std::abs(signed_area2(t));
      }
      if (std::abs(area - std::abs(signed_area2(pts))) > 1e-6 * std::max(1.0, area))
        fail(where + ": bad mesh: the outline cannot be triangulated");
      for (std::size_t k = 0; k + 2 < tris.size(); k += 3) {
        std::array<int, 3> e = {-1, -1, -1};
        int slot = 0;
        auto add = [&](int id) {
          if (slot < 3 && std::find(e.begin(), e.end(), id) == e.end()) e[slot++] = id;
        };
        for (int a = 0; a < 3; ++a) {  // own outline edges first
          const int i = tris[k + a], j = tris[k + (a + 1) % 3];
          if ((i + 1) % n == j) add(i);
          if ((j + 1) % n == i) add(j);
        }
        for (int a = 0; a < 3; ++a) {  // then the edges at its corners
          add(tris[k + a]);
          add((tris[k + a] + n - 1) % n);
        }
        edges.push_back(e);
      }
      break;
    }
  }
  if (std::abs(signed_area2(pts)) < 1e-12 && mesh != Mesh::kLadder)
    fail(where + ": bad mesh: the outline has no area");
}

// --- Deformation keys ----------------------------------------------------

std::vector<Vec2> key_offsets(const Json& key, const Json& base_shape,
                              const std::vector<Vec2>& base, const std::string& where) {
  std::vector<Vec2> target = base;
  if (key.contains("shape")) {
    Json patched = base_shape;
    const std::string kind = base_shape.begin().key();
    const Json& patch = field(key, "shape", where);
    if (!patch.is_object()) fail(where + ": shape: expected an object of shape fields");
    patched[kind].merge_patch(patch);
    target = make_outline(patched, where + ": shape").points;
    if (target.size() != base.size())
      fail(where + ": bad mesh: the key's shape has " + std::to_string(target.size()) +
           " vertices, B0 has " + std::to_string(base.size()));
  }
  if (key.contains("offsets")) {
    const auto offsets = points(field(key, "offsets", where), where + ": offsets");
    if (offsets.size() != base.size())
      fail(where + ": bad mesh: " + std::to_string(offsets.size()) + " offsets for " +
           std::to_string(base.size()) + " vertices");
    for (std::size_t i = 0; i < base.size(); ++i) target[i] = target[i] + offsets[i];
  }
  const Vec2 origin =
      key.contains("origin") ? vec2(field(key, "origin", where), where + ": origin") : Vec2{};
  const Vec2 scale =
      key.contains("scale") ? vec2(field(key, "scale", where), where + ": scale") : Vec2{1, 1};
  const double angle = number_or(key, "rotate_deg", 0, where) * std::numbers::pi / 180;
  const Vec2 shift = key.contains("translate")
                         ? vec2(field(key, "translate", where), where + ": translate")
                         : Vec2{};
  std::vector<Vec2> out(base.size());
  for (std::size_t i = 0; i < base.size(); ++i) {
    const Vec2 d = target[i] - origin;
    const Vec2 s{d.x * scale.x, d.y * scale.y};
    const Vec2 r{s.x * std::cos(angle) - s.y * std::sin(angle),
                 s.x * std::sin(angle) + s.y * std::cos(angle)};
    out[i] = origin + r + shift - base[i];
  }
  return out;
}

int param_of(const Rig& rig, const Json& j, const std::string& where) {
  const std::string name = str(j, where + ": param");
  const int index = rig.param_index(name);
  if (index < 0) fail(where + ": unknown parameter '" + name + "'");
  return index;
}

Blendshape parse_blendshape(const Rig& rig, const Json& spec, const Json& base_shape,
                            const std::vector<Vec2>& base, const std::string& where) {
  check_keys(spec, {"param", "keys"}, where);
  if (!spec.contains("param") || !spec.contains("keys") || !field(spec, "keys", where).is_array())
    fail(where + ": needs 'param' and a list of 'keys'");
  Blendshape b;
  b.param = param_of(rig, field(spec, "param", where), where);
  const ParamRange& range = rig.params[b.param];
  std::vector<std::pair<double, std::vector<Vec2>>> keys;
  keys.push_back({range.rest, std::vector<Vec2>(base.size())});
  for (const auto& key : field(spec, "keys", where)) {
    check_keys(key, {"at", "shape", "offsets", "translate", "scale", "origin", "rotate_deg"},
               where + ": key");
    if (!key.contains("at")) fail(where + ": key: missing 'at'");
    const double at = number(field(key, "at", where), where + ": key: at");
    const std::string kw = where + ": key at " + std::to_string(at);
    if (at < range.min || at > range.max) fail(kw + ": outside the range of '" + range.name + "'");
    if (std::abs(at - range.rest) < 1e-12) fail(kw + ": the rest value is B0 itself");
    for (const auto& k : keys)
      if (std::abs(k.first - at) < 1e-12) fail(kw + ": duplicate key");
    keys.push_back({at, key_offsets(key, base_shape, base, kw)});
  }
  std::sort(keys.begin(), keys.end(),
            [](const auto& a, const auto& c) { return a.first < c.first; });
  for (auto& [at, offsets] : keys) {
    b.at.push_back(at);
    b.offsets.push_back(std::move(offsets));
  }
  return b;
}

void parse_views(const Json& list, const Json& base_shape, Part& part, const std::string& where) {
  if (!list.is_array()) fail(where + ": views: expected a list");
  part.yaw_keys = {ViewKey{}};
  part.pitch_keys = {ViewKey{}};
  for (const auto& v : list) {
    check_keys(v, {"yaw", "pitch", "offset", "scale", "depth", "shape", "offsets"},
               where + ": view");
    const bool yaw = v.contains("yaw"), pitch = v.contains("pitch");
    if (yaw == pitch) fail(where + ": view: give exactly one of 'yaw' or 'pitch'");
    ViewKey key;
    key.angle_deg = number(field(v, yaw ? "yaw" : "pitch", where), where + ": view angle");
    if (key.angle_deg == 0) fail(where + ": view: the 0 view is the rest pose itself");
    const std::string kw = where + ": view " + (yaw ? "yaw " : "pitch ") +
                           std::to_string(static_cast<int>(key.angle_deg));
    if (v.contains("offset")) key.offset = vec2(field(v, "offset", where), kw + ": offset");
    if (v.contains("scale")) key.scale = vec2(field(v, "scale", where), kw + ": scale");
    key.depth = number_or(v, "depth", 0, kw);
    if (v.contains("shape") || v.contains("offsets")) {
      Json sub = Json::object();
      if (v.contains("shape")) sub["shape"] = field(v, "shape", where);
      if (v.contains("offsets")) sub["offsets"] = field(v, "offsets", where);
      key.shape = key_offsets(sub, base_shape, part.base, kw);
    }
    auto& keys = yaw ? part.yaw_keys : part.pitch_keys;
    for (const auto& k : keys)
      if (k.angle_deg == key.angle_deg) fail(kw + ": duplicate view");
    keys.push_back(std::move(key));
  }
  for (auto* keys : {&part.yaw_keys, &part.pitch_keys}) {
    std::sort(keys->begin(), keys->end(),
              [](const ViewKey& a, const ViewKey& b) { return a.angle_deg < b.angle_deg; });
  }
}

// --- Mirroring -------------------------------------------------------------

std::string swap_sides(std::string name) {
  auto swap_once = [&](const std::string& a, const std::string& b) {
    const auto pos = name.find(a);
    if (pos == std::string::npos) return false;
    name.replace(pos, a.size(), b);
    return true;
  };
  if (!swap_once("left", "right")) swap_once("right", "left");
  return name;
}

int mirrored_param(int param) {
  switch (param) {
    case kEyeOpenL:
      return kEyeOpenR;
    case kEyeOpenR:
      return kEyeOpenL;
    case kBrowL:
      return kBrowR;
    case kBrowR:
      return kBrowL;
    default:
      return param;
  }
}

bool param_is_signed_x(int param) {
  return param == kYaw || param == kRoll || param == kGazeX;
}

Part mirror_part(const Part& src, std::string name) {
  Part out = src;
  out.name = std::move(name);
  out.anchor.x = -src.anchor.x;
  auto flip = [](std::vector<Vec2>& v) {
    for (auto& p : v) p.x = -p.x;
  };
  flip(out.base);
  for (Blendshape& b : out.blendshapes) {
    for (auto& o : b.offsets) flip(o);
    b.param = mirrored_param(b.param);
    if (param_is_signed_x(b.param)) {
      for (double& at : b.at) at = -at;
      std::reverse(b.at.begin(), b.at.end());
      std::reverse(b.offsets.begin(), b.offsets.end());
    }
  }
  if (out.opacity.param >= 0) {
    out.opacity.param = mirrored_param(out.opacity.param);
    if (param_is_signed_x(out.opacity.param)) {
      for (double& at : out.opacity.at) at = -at;
      std::reverse(out.opacity.at.begin(), out.opacity.at.end());
      std::reverse(out.opacity.values.begin(), out.opacity.values.end());
    }
  }
  for (ViewKey& k : out.yaw_keys) {
    k.angle_deg = -k.angle_deg;
    k.offset.x = -k.offset.x;
    flip(k.shape);
  }
  std::reverse(out.yaw_keys.begin(), out.yaw_keys.end());
  for (ViewKey& k : out.pitch_keys) {
    k.offset.x = -k.offset.x;
    flip(k.shape);
  }
  return out;
}

// --- Parts -------------------------------------------------------------------

struct PendingClip {
  int part;
  std::string target;
};

Part parse_part(const Rig& rig, const Json& spec, const std::string& origin,
                std::vector<PendingClip>& clips) {
  if (!spec.is_object()) fail(origin + ": parts: each part must be an object");
  if (!spec.contains("name")) fail(origin + ": a part has no 'name'");
  const std::string name = str(field(spec, "name", origin), origin + ": part name");
  const std::string where = origin + ": part '" + name + "'";
  if (rig.part_index(name) >= 0) fail(where + ": duplicate part name");

  if (spec.contains("mirror_of")) {
    check_keys(spec, {"name", "mirror_of"}, where);
    const std::string of = str(field(spec, "mirror_of", where), where + ": mirror_of");
    const int src = rig.part_index(of);
    if (src < 0) fail(where + ": mirror_of: no earlier part '" + of + "'");
    Part out = mirror_part(rig.parts[src], name);
    // Clips resolve after all parts are read: the mirror clips to the
    // mirrored target ("eye_white_left" -> "eye_white_right").
    for (const auto& c : clips) {
      if (c.part == src) {
        clips.push_back({static_cast<int>(rig.parts.size()), swap_sides(c.target)});
        break;
      }
    }
    return out;
  }

  check_keys(spec,
             {"name", "shape", "anchor", "anchor_of", "attach", "decal", "fill", "opacity",
              "stroke", "clip", "blendshapes", "views", "layer"},
             where);
  Part part;
  part.name = name;
  if (!spec.contains("shape")) fail(where + ": missing 'shape'");
  const Json& shape = field(spec, "shape", where);
  const Outline outline = make_outline(shape, where + ": shape");
  part.base = outline.points;
  triangulate(part, outline.mesh, where);

  if (spec.contains("anchor") && spec.contains("anchor_of"))
    fail(where + ": give 'anchor' or 'anchor_of', not both");
  if (spec.contains("anchor")) part.anchor = vec3(field(spec, "anchor", where), where + ": anchor");
  if (spec.contains("anchor_of")) {
    const std::string of = str(field(spec, "anchor_of", where), where + ": anchor_of");
    const int src = rig.part_index(of);
    if (src < 0) fail(where + ": anchor_of: no earlier part '" + of + "'");
    part.anchor = rig.parts[src].anchor;
  }
  if (spec.contains("attach")) {
    const std::string a = str(field(spec, "attach", where), where + ": attach");
    if (a == "body")
      part.attachment = Attachment::kBody;
    else if (a == "rigid")
      part.attachment = Attachment::kRigid;
    else if (a == "surface")
      part.attachment = Attachment::kSurface;
    else
      fail(where + ": attach: '" + a + "' is not body, rigid or surface");
  }
  if (spec.contains("decal")) {
    if (!field(spec, "decal", where).is_boolean()) fail(where + ": decal: expected true or false");
    part.decal = field(spec, "decal", where).get<bool>();
  }

  // Fill: a colour, a linear gradient, or none.
  part.colours.assign(part.base.size(), Rgba{0, 0, 0, 0});
  const Json* fill_spec = spec.contains("fill") ? &field(spec, "fill", where) : nullptr;
  part.filled = fill_spec != nullptr && !(fill_spec->is_string() && *fill_spec == "none");
  if (part.filled) {
    const Json& fill = *fill_spec;
    if (fill.is_object()) {
      check_keys(fill, {"linear"}, where + ": fill");
      const Json& lin = field(fill, "linear", where + ": fill");
      check_keys(lin, {"from", "to", "colours"}, where + ": fill linear");
      const Vec2 from = vec2(lin.value("from", Json()), where + ": fill linear: from");
      const Vec2 to = vec2(lin.value("to", Json()), where + ": fill linear: to");
      const Json& cs = lin.value("colours", Json());
      if (!cs.is_array() || cs.size() != 2) fail(where + ": fill linear: needs 2 colours");
      const Rgba c0 = colour(cs[0], where + ": fill"), c1 = colour(cs[1], where + ": fill");
      const Vec2 d = to - from;
      const double len2 = d.x * d.x + d.y * d.y;
      if (len2 < 1e-12) fail(where + ": fill linear: 'from' and 'to' coincide");
      for (std::size_t i = 0; i < part.base.size(); ++i) {
        const Vec2 p = part.base[i] - from;
        const float t = static_cast<float>(std::clamp((p.x * d.x + p.y * d.y) / len2, 0.0, 1.0));
        part.colours[i] = {c0.r + (c1.r - c0.r) * t, c0.g + (c1.g - c0.g) * t,
                           c0.b + (c1.b - c0.b) * t, c0.a + (c1.a - c0.a) * t};
      }
    } else {
      part.colours.assign(part.base.size(), colour(fill, where + ": fill"));
    }
  }

  part.opacity = {-1, {0}, {1}};
  if (spec.contains("opacity")) {
    const Json& op = field(spec, "opacity", where);
    if (op.is_number()) {
      part.opacity.values = {std::clamp(number(op, where + ": opacity"), 0.0, 1.0)};
    } else {
      check_keys(op, {"param", "keys"}, where + ": opacity");
      part.opacity.param = param_of(rig, op.value("param", Json()), where + ": opacity");
      const Json& keys = op.value("keys", Json());
      if (!keys.is_array() || keys.empty())
        fail(where + ": opacity: needs keys [[at, value], ...]");
      std::vector<std::pair<double, double>> kv;
      for (const auto& k : keys) {
        const Vec2 p = vec2(k, where + ": opacity key");
        kv.push_back({p.x, std::clamp(p.y, 0.0, 1.0)});
      }
      std::sort(kv.begin(), kv.end());
      part.opacity.at.clear();
      part.opacity.values.clear();
      for (auto [a, v] : kv) {
        part.opacity.at.push_back(a);
        part.opacity.values.push_back(v);
      }
    }
  }

  if (spec.contains("stroke")) {
    const Json& s = field(spec, "stroke", where);
    check_keys(s, {"colour", "width", "closed", "from", "to"}, where + ": stroke");
    Stroke stroke;
    stroke.colour = colour(s.value("colour", Json()), where + ": stroke colour");
    stroke.width = number_or(s, "width", 0.024, where + ": stroke");
    if (stroke.width <= 0) fail(where + ": stroke: width must be positive");
    stroke.from = count_or(s, "from", outline.stroke_from, where + ": stroke");
    stroke.to = count_or(s, "to", outline.stroke_to, where + ": stroke");
    stroke.closed = outline.stroke_closed;
    if (s.contains("closed")) {
      if (!field(s, "closed", where).is_boolean())
        fail(where + ": stroke: closed: expected true or false");
      stroke.closed = field(s, "closed", where).get<bool>();
    }
    const int n = static_cast<int>(part.base.size());
    if (stroke.from < 0 || stroke.to > n || stroke.to - stroke.from < 2)
      fail(where + ": stroke: vertex range " + std::to_string(stroke.from) + ".." +
           std::to_string(stroke.to) + " is not within the outline's " + std::to_string(n));
    part.stroke = stroke;
  }

  if (spec.contains("blendshapes")) {
    const Json& list = field(spec, "blendshapes", where);
    if (!list.is_array()) fail(where + ": blendshapes: expected a list");
    for (const auto& b : list)
      part.blendshapes.push_back(
          parse_blendshape(rig, b, shape, part.base, where + ": blendshape"));
  }
  part.yaw_keys = {ViewKey{}};
  part.pitch_keys = {ViewKey{}};
  if (spec.contains("views")) parse_views(field(spec, "views", where), shape, part, where);
  if (spec.contains("clip"))
    clips.push_back(
        {static_cast<int>(rig.parts.size()), str(field(spec, "clip", where), where + ": clip")});
  if (!part.filled && !part.stroke) fail(where + ": neither a fill nor a stroke: nothing to draw");
  return part;
}

void parse_params(Rig& rig, const Json* declared, const std::string& origin) {
  rig.params = standard_params();
  if (declared == nullptr) return;
  if (!declared->is_object()) fail(origin + ": parameters: expected an object");
  for (const auto& [name, spec] : declared->items()) {
    const std::string where = origin + ": parameter '" + name + "'";
    check_keys(spec, {"min", "max", "rest"}, where);
    int index = rig.param_index(name);
    if (index < 0) {
      if (name.empty() ||
          name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
        fail(where + ": a free parameter's name is lower_case_with_underscores");
      rig.params.push_back({name, 0, 1, 0});
      index = static_cast<int>(rig.params.size()) - 1;
    }
    ParamRange& p = rig.params[index];
    p.min = number_or(spec, "min", p.min, where);
    p.max = number_or(spec, "max", p.max, where);
    p.rest = number_or(spec, "rest", p.rest, where);
    if (!(p.min < p.max) || p.rest < p.min || p.rest > p.max)
      fail(where + ": needs min < max and rest within them");
  }
}

Rig parse(const Json& root, const std::string& origin) {
  check_keys(root, {"format", "version", "name", "head", "parameters", "parts", "comment"}, origin);
  if (!root.contains("format") || field(root, "format", origin) != kRigFormatName)
    fail(origin + ": not a rig file ('format' must be \"" + std::string(kRigFormatName) + "\")");
  if (!root.contains("version") || !field(root, "version", origin).is_number_integer())
    fail(origin + ": missing integer 'version'");
  const int version = field(root, "version", origin).get<int>();
  if (version != kRigFormatVersion)
    fail(origin + ": rig format version " + std::to_string(version) +
         " is not supported (this "
         "build reads version " +
         std::to_string(kRigFormatVersion) + ")");
  Rig rig;
  rig.origin = origin;
  rig.name = root.contains("name") ? str(field(root, "name", origin), origin + ": name") : origin;
  if (root.contains("head")) {
    const Json& h = field(root, "head", origin);
    const std::string where = origin + ": head";
    check_keys(h, {"radii", "surface_depth", "neck_pivot", "max_yaw_deg", "max_pitch_deg"}, where);
    if (h.contains("radii")) rig.head_radii = vec2(field(h, "radii", where), where + ": radii");
    if (rig.head_radii.x <= 0 || rig.head_radii.y <= 0) fail(where + ": radii must be positive");
    rig.surface_depth = number_or(h, "surface_depth", rig.surface_depth, where);
    if (h.contains("neck_pivot"))
      rig.neck_pivot = vec2(field(h, "neck_pivot", where), where + ": neck_pivot");
    rig.max_yaw_deg = number_or(h, "max_yaw_deg", rig.max_yaw_deg, where);
    rig.max_pitch_deg = number_or(h, "max_pitch_deg", rig.max_pitch_deg, where);
  }
  parse_params(rig, root.contains("parameters") ? &field(root, "parameters", origin) : nullptr,
               origin);
  if (!root.contains("parts") || !field(root, "parts", origin).is_array() ||
      field(root, "parts", origin).empty())
    fail(origin + ": needs a non-empty list 'parts'");
  std::vector<PendingClip> clips;
  for (const auto& spec : field(root, "parts", origin))
    rig.parts.push_back(parse_part(rig, spec, origin, clips));
  for (const auto& c : clips) {
    const std::string where = origin + ": part '" + rig.parts[c.part].name + "'";
    const int target = rig.part_index(c.target);
    if (target < 0) fail(where + ": clip target '" + c.target + "' does not exist");
    if (target == c.part) fail(where + ": clip target is the part itself");
    if (!rig.parts[target].filled) fail(where + ": clip target '" + c.target + "' has no fill");
    rig.parts[c.part].clip = target;
  }
  for (std::size_t i = 0; i < rig.parts.size(); ++i) {
    int at = static_cast<int>(i);
    for (std::size_t steps = 0; at >= 0; ++steps) {
      if (steps > rig.parts.size())
        fail(origin + ": part '" + rig.parts[i].name + "': clip targets form a cycle");
      at = rig.parts[at].clip;
    }
  }
  return rig;
}

}  // namespace

int Rig::param_index(std::string_view name) const {
  for (std::size_t i = 0; i < params.size(); ++i)
    if (params[i].name == name) return static_cast<int>(i);
  return -1;
}

int Rig::part_index(std::string_view name) const {
  for (std::size_t i = 0; i < parts.size(); ++i)
    if (parts[i].name == name) return static_cast<int>(i);
  return -1;
}

Result<Rig> parse_rig(std::string_view json_text, const std::string& origin) {
  Result<Json> root = parse_json(json_text, origin);
  if (!root.ok()) return root.error();
  return json_reader::run_reading(origin, [&] { return parse(root.value(), origin); });
}

std::vector<ParamRange> standard_params() {
  return {{"yaw", -45, 45, 0},     {"pitch", -30, 30, 0},   {"roll", -90, 90, 0},
          {"eye_open_l", 0, 1, 1}, {"eye_open_r", 0, 1, 1}, {"brow_l", 0, 1, 0},
          {"brow_r", 0, 1, 0},     {"mouth_open", 0, 1, 0}, {"mouth_wide", -1, 1, 0},
          {"smile", 0, 1, 0},      {"gaze_x", -1, 1, 0},    {"gaze_y", -1, 1, 0},
          {"breath", 0, 1, 0}};
}

Result<Rig> load_rig(const std::string& path) {
  if (path.ends_with(".vdfes")) {  // a premium rig: a built VDFES model
    auto model = vdfes::read_model(path);
    if (!model.ok()) return model.error();
    Rig rig;
    rig.name = model->character;
    rig.origin = path;
    rig.params = standard_params();
    // The key grid bounds the shape, not the turn: beyond it the edge keys
    // hold and the head still turns (design 2, "Key grid").
    rig.params[kYaw] = {"yaw", -90, 90, 0};
    rig.params[kPitch] = {"pitch", -45, 45, 0};
    rig.max_yaw_deg = 90;
    rig.max_pitch_deg = 45;
    rig.premium = std::make_shared<const vdfes::Model>(std::move(model).value());
    return rig;
  }
  Result<std::string> text = read_regular_file(path, kMaxRigBytes, "rig file");
  if (!text.ok()) return text.error();
  return parse_rig(text.value(), path);
}

std::string builtin_rig_path(std::string_view name) {
  return std::string(TOONFACE_RIGS_DIR) + "/" + std::string(name) + ".json";
}

}  // namespace toonface::avatar
