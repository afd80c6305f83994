#include "avatar/vdfes/build/character.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "common/json_file.hpp"
#include "common/json_reader.hpp"

namespace toonface::vdfes {
namespace {

using json = nlohmann::json;

using json_reader::check_keys;
using json_reader::fail;
using json_reader::field;
using json_reader::number;

std::string text(const json& object, const char* key, const std::string& where) {
  const json& v = field(object, key, where);
  if (!v.is_string()) fail(where + "." + key + ": expected a string");
  return v.get<std::string>();
}

std::array<double, 3> triple(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) fail(where + ": expected [x, y, z]");
  return {number(v[0], where), number(v[1], where), number(v[2], where)};
}

std::vector<double> ascending(const json& v, const std::string& where) {
  if (!v.is_array() || v.empty()) fail(where + ": expected a list of angles in degrees");
  std::vector<double> out;
  for (const json& a : v) {
    const double d = number(a, where);
    if (d < -90 || d > 90) fail(where + ": " + a.dump() + " is outside -90..90");
    if (!out.empty() && d <= out.back()) fail(where + ": expected ascending angles");
    out.push_back(d);
  }
  return out;
}

std::array<double, 3> colour(const std::string& hex, const std::string& where) {
  const auto digit = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
  if (hex.size() != 7 || hex[0] != '#' || !std::all_of(hex.begin() + 1, hex.end(), digit))
    fail(where + ": '" + hex + "': expected a colour as #rrggbb");
  std::array<double, 3> out{};
  for (int i = 0; i < 3; ++i) out[i] = std::stoi(hex.substr(1 + 2 * i, 2), nullptr, 16) / 255.0;
  return out;
}

template <typename E>
E one_of(const std::string& value, std::initializer_list<std::pair<std::string_view, E>> names,
         const std::string& where) {
  std::string all;
  for (const auto& [name, e] : names) {
    if (value == name) return e;
    all += (all.empty() ? "" : ", ") + std::string(name);
  }
  fail(where + ": '" + value + "' is not one of " + all);
}

Component parse_component(const json& j, const std::string& where) {
  check_keys(j,
             {"name", "type", "parent", "strokes", "depth", "anchors", "mirror", "colour", "solver",
              "gaze"},
             where);
  Component c;
  c.name = text(j, "name", where);
  if (c.name.empty() || c.name.find('.') != std::string::npos)
    fail(where + ".name: '" + c.name + "': expected a name without '.'");
  const std::string w = where + " '" + c.name + "'";
  c.type = one_of<ComponentType>(text(j, "type", w),
                                 {{"closed", ComponentType::kClosed},
                                  {"patch", ComponentType::kPatch},
                                  {"extrude", ComponentType::kExtrude},
                                  {"curve", ComponentType::kCurve}},
                                 w + ".type");
  if (j.contains("parent") && !j["parent"].is_null()) c.parent = text(j, "parent", w);
  const json& strokes = field(j, "strokes", w);
  if (!strokes.is_array() || strokes.empty()) fail(w + ".strokes: expected a list of roles");
  for (const json& r : strokes) {
    if (!r.is_string()) fail(w + ".strokes: expected role names");
    const std::string role = r.get<std::string>();
    if (!role_rule(role))
      fail(w + ".strokes: '" + role +
           "' is not a stroke role (silhouette, outline, base, profile, curve)");
    if (std::find(c.roles.begin(), c.roles.end(), role) != c.roles.end())
      fail(w + ".strokes: '" + role + "' twice");
    c.roles.push_back(role);
  }
  // What each type is built from (design 2).
  const auto has = [&](const char* role) {
    return std::find(c.roles.begin(), c.roles.end(), role) != c.roles.end();
  };
  switch (c.type) {
    case ComponentType::kClosed:
      if (!has("silhouette")) fail(w + ": a closed component needs a 'silhouette' stroke");
      break;
    case ComponentType::kPatch:
      if (!has("outline")) fail(w + ": a patch needs an 'outline' stroke");
      break;
    case ComponentType::kExtrude:
      if (!has("base") || !has("profile"))
        fail(w + ": an extruded component needs 'base' and 'profile' strokes");
      break;
    case ComponentType::kCurve:
      if (!has("curve")) fail(w + ": a curve component needs a 'curve' stroke");
      break;
  }
  c.depth = one_of<DepthRule>(text(j, "depth", w),
                              {{"inflate", DepthRule::kInflate},
                               {"surface", DepthRule::kSurface},
                               {"profile", DepthRule::kProfile},
                               {"mirror", DepthRule::kMirror}},
                              w + ".depth");
  if ((c.depth == DepthRule::kInflate) != (c.type == ComponentType::kClosed))
    fail(w + ".depth: a closed component is inflated, and only a closed one");
  c.anchors = one_of<AnchorRule>(text(j, "anchors", w),
                                 {{"ends", AnchorRule::kEnds}, {"extremes", AnchorRule::kExtremes}},
                                 w + ".anchors");
  if (j.contains("mirror") && !j["mirror"].is_null()) c.mirror = text(j, "mirror", w);
  if (c.depth == DepthRule::kMirror && c.mirror.empty())
    fail(w + ".depth: 'mirror' needs a mirror partner");
  c.colour = colour(text(j, "colour", w), w + ".colour");
  if (j.contains("gaze")) {
    if (!j["gaze"].is_boolean()) fail(w + ".gaze: expected true or false");
    c.gaze = j["gaze"].get<bool>();
  }
  if (j.contains("solver")) {
    const json& s = j["solver"];
    check_keys(s, {"laplacian_weight", "constraint_weight", "iterations"}, w + ".solver");
    if (s.contains("laplacian_weight"))
      c.solver.laplacian = number(s["laplacian_weight"], w + ".solver.laplacian_weight");
    if (s.contains("constraint_weight"))
      c.solver.constraint = number(s["constraint_weight"], w + ".solver.constraint_weight");
    if (s.contains("iterations")) {
      if (!s["iterations"].is_number_integer() || s["iterations"].get<long long>() < 1 ||
          s["iterations"].get<long long>() > 100)
        fail(w + ".solver.iterations: expected an integer 1..100");
      c.solver.iterations = s["iterations"].get<int>();
    }
    if (c.solver.laplacian < 0 || c.solver.constraint <= 0)
      fail(w + ".solver: weights must be positive");
  }
  return c;
}

CharacterTemplate parse(const json& j, const std::string& origin) {
  check_keys(
      j,
      {"format", "version", "character", "bounding_box", "symmetric", "grid", "sets", "components"},
      origin);
  CharacterTemplate t;
  t.name = text(j, "character", origin);
  const json& box = field(j, "bounding_box", origin);
  check_keys(box, {"min", "max"}, origin + ": bounding_box");
  t.box_min = triple(field(box, "min", origin + ": bounding_box"), origin + ": bounding_box.min");
  t.box_max = triple(field(box, "max", origin + ": bounding_box"), origin + ": bounding_box.max");
  for (int i = 0; i < 3; ++i)
    if (t.box_max[i] <= t.box_min[i]) fail(origin + ": bounding_box: max must exceed min");
  const json& symmetric = field(j, "symmetric", origin);
  if (!symmetric.is_boolean()) fail(origin + ": symmetric: expected true or false");
  t.symmetric = symmetric.get<bool>();
  const json& grid = field(j, "grid", origin);
  check_keys(grid, {"latitudes_deg", "longitudes_deg"}, origin + ": grid");
  t.latitudes_deg =
      ascending(field(grid, "latitudes_deg", origin + ": grid"), origin + ": grid.latitudes_deg");
  t.longitudes_deg =
      ascending(field(grid, "longitudes_deg", origin + ": grid"), origin + ": grid.longitudes_deg");
  const auto in = [](const std::vector<double>& v, double a) {
    return std::find(v.begin(), v.end(), a) != v.end();
  };
  if (!in(t.latitudes_deg, 0) || !in(t.longitudes_deg, 0) || !in(t.longitudes_deg, 90))
    fail(origin + ": grid: the front (0, 0) and side (0, 90) views must be key views");
  if (t.symmetric)
    for (double lon : t.longitudes_deg)
      if (!in(t.longitudes_deg, -lon))
        fail(origin + ": grid.longitudes_deg: a symmetric character's grid is symmetric (" +
             json(lon).dump() + " without " + json(-lon).dump() + ")");
  if (!t.symmetric && !in(t.longitudes_deg, -90))
    fail(origin + ": grid: an asymmetric character needs the other side (0, -90) too");

  const json& components = field(j, "components", origin);
  if (!components.is_array() || components.empty()) fail(origin + ": components: expected a list");
  for (std::size_t i = 0; i < components.size(); ++i) {
    Component c =
        parse_component(components[i], origin + ": components[" + std::to_string(i) + "]");
    const std::string w = origin + ": component '" + c.name + "'";
    if (t.find(c.name)) fail(w + ": defined twice");
    if (!c.parent.empty() && !t.find(c.parent))
      fail(w + ": parent '" + c.parent + "' is not an earlier component");
    if (c.parent.empty() && i > 0) fail(w + ": only the first component is the root");
    t.components.push_back(std::move(c));
  }
  for (const Component& c : t.components) {
    if (c.mirror.empty()) continue;
    const Component* m = t.find(c.mirror);
    const std::string w = origin + ": component '" + c.name + "'";
    if (m == nullptr) fail(w + ": mirror '" + c.mirror + "' is not a component");
    if (m->mirror != c.name) fail(w + ": mirror '" + c.mirror + "' does not name it back");
    if (m->type != c.type || m->roles != c.roles)
      fail(w + ": mirror '" + c.mirror + "' is built differently (type or strokes)");
    if (m->depth == DepthRule::kMirror && c.depth == DepthRule::kMirror)
      fail(w + ": it and its mirror both take the other's depth");
  }

  const json& sets = field(j, "sets", origin);
  if (!sets.is_array() || sets.empty()) fail(origin + ": sets: expected a list");
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const std::string where = origin + ": sets[" + std::to_string(i) + "]";
    const json& s = sets[i];
    check_keys(s, {"name", "svg", "views", "changes"}, where);
    ExpressionSet set;
    set.name = text(s, "name", where);
    set.svg = text(s, "svg", where);
    if (set.svg.empty() || set.svg.front() == '/' || set.svg.find("..") != std::string::npos)
      fail(where + ".svg: '" + set.svg + "': expected a file name in the template's folder");
    set.every_view = one_of<bool>(text(s, "views", where), {{"grid", true}, {"front_side", false}},
                                  where + ".views");
    if (s.contains("changes")) {
      const json& ch = s["changes"];
      if (!ch.is_array()) fail(where + ".changes: expected a list of components");
      for (const json& c : ch) {
        if (!c.is_string() || !t.find(c.get<std::string>()))
          fail(where + ".changes: " + c.dump() + " is not a component");
        set.changes.push_back(c.get<std::string>());
      }
    }
    for (const ExpressionSet& other : t.sets)
      if (other.name == set.name) fail(where + ": set '" + set.name + "' twice");
    t.sets.push_back(std::move(set));
  }
  if (t.sets.front().name != "neutral" || !t.sets.front().every_view)
    fail(origin + ": sets: the first set is \"neutral\", drawn at every key view (\"grid\")");
  return t;
}

}  // namespace

std::optional<RoleRule> role_rule(const std::string& role) {
  if (role == "silhouette") return RoleRule{true, true, true};
  if (role == "outline" || role == "base") return RoleRule{true, true, false};
  if (role == "profile") return RoleRule{false, false, true};
  if (role == "curve") return RoleRule{false, true, false};
  return std::nullopt;
}

const Component* CharacterTemplate::find(const std::string& component) const {
  for (const Component& c : components)
    if (c.name == component) return &c;
  return nullptr;
}

std::vector<View> CharacterTemplate::views_of(const ExpressionSet& set) const {
  std::vector<View> out;
  if (!set.every_view) {
    out = {{0, 0}, {0, 90}};
    if (!symmetric) out.push_back({0, -90});
    return out;
  }
  for (double lat : latitudes_deg)
    for (double lon : longitudes_deg)
      if (!symmetric || lon >= 0) out.push_back({lat, lon});
  return out;
}

Result<CharacterTemplate> parse_template(const std::string& text_in, const std::string& origin) {
  auto j = parse_json(text_in, origin);
  if (!j.ok()) return j.error();
  if (Status s = check_format(*j, origin, "toonface-vdfes-template", kTemplateVersion); !s.ok())
    return s.error();
  return json_reader::run_reading(origin, [&] { return parse(*j, origin); });
}

Result<CharacterTemplate> read_template(const std::string& path) {
  auto text_in = read_regular_file(path, kMaxJsonModelBytes, "template file");
  if (!text_in.ok()) return text_in.error();
  return parse_template(*text_in, path);
}

}  // namespace toonface::vdfes
