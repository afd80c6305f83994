#include "portrait/organ_library.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "common/check.hpp"
#include "common/json_file.hpp"
#include "portrait/colours.hpp"
#include "portrait/drawing.hpp"

namespace toonface::portrait {
namespace {

using json = nlohmann::json;

std::optional<Point> point_of(const json& j) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number()) return std::nullopt;
  // Head units, y up (the rig's axes), to the descriptors' y down.
  const Point p{j[0].get<double>(), -j[1].get<double>()};
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  return p;
}

bool valid_name(const std::string& name) {
  return !name.empty() && name.size() <= 40 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

// Every "$key" string under `j` names a palette colour.
std::optional<std::string> unknown_colour_key(const json& j,
                                              const std::map<std::string, std::string>& palette) {
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (!s.empty() && s[0] == '$' && !palette.contains(s.substr(1))) return s;
    return std::nullopt;
  }
  if (j.is_structured())
    for (const auto& item : j)
      if (auto bad = unknown_colour_key(item, palette)) return bad;
  return std::nullopt;
}

Result<json> parts_of(const json& holder, const std::string& where,
                      const std::vector<std::string>& layers,
                      const std::map<std::string, std::string>& palette) {
  if (!holder.contains("parts") || !holder["parts"].is_array())
    return Error{where + ": parts: expected a list"};
  for (const json& part : holder["parts"]) {
    if (!part.is_object() || !part.contains("name") || !part["name"].is_string())
      return Error{where + ": parts: every part needs a name"};
    const std::string name = part["name"].get<std::string>();
    // A mirror takes its original's layer.
    if (!part.contains("mirror_of")) {
      if (!part.contains("layer") || !part["layer"].is_string() ||
          std::find(layers.begin(), layers.end(), part["layer"].get<std::string>()) == layers.end())
        return Error{where + ": part '" + name +
                     "': its layer must be one of the library's layers"};
    }
    if (auto bad = unknown_colour_key(part, palette))
      return Error{where + ": part '" + name + "': colour " + *bad + " is not in the palette"};
  }
  return holder["parts"];
}

DescriptorSpread spread_of(const std::vector<Variant>& variants) {
  DescriptorSpread s;
  const std::size_t n = variants.front().descriptor.size();
  for (std::size_t i = 0; i < n; ++i) {
    double mean = 0;
    for (const Variant& v : variants) mean += v.descriptor[i];
    mean /= static_cast<double>(variants.size());
    double var = 0;
    for (const Variant& v : variants) var += (v.descriptor[i] - mean) * (v.descriptor[i] - mean);
    s.median.push_back(mean);
    // A descriptor all variants share says nothing about which to pick; the
    // floor keeps it from dividing by 0 (its z is then 0 for every variant).
    s.scale.push_back(std::max(std::sqrt(var / static_cast<double>(variants.size())), 1e-6));
  }
  return s;
}

// The image classes' variants measured on their drawings: each drawn over
// the library's base parts and default face, in the palette's colours, on
// a grey that is neither skin nor hair, and measured as a photo would be.
Status measure_drawings(OrganLibrary& lib, const FacePoints& canonical, const std::string& origin) {
  const DrawingFrame frame;
  FacePoints px;  // the canonical landmarks in the drawing's pixels (y down)
  for (int i = 0; i < kFacePointCount; ++i) {
    const cv::Point2d p = frame.to_px({canonical[i].x, -canonical[i].y});
    px[i] = {p.x, p.y};
  }
  FeatureColours colours;
  colours.skin = lab_from_hex(lib.palette.count("skin") ? lib.palette.at("skin") : "#ffddbd");
  if (lib.palette.count("hair")) colours.hair = lab_from_hex(lib.palette.at("hair"));
  const OrganClass& face = lib.of("face");
  for (OrganClass& oc : lib.classes) {
    if (!oc.image) continue;
    for (Variant& v : oc.variants) {
      json parts = lib.base_parts;
      for (const json& p : face.variants.front().parts) parts.push_back(p);
      for (const json& p : v.parts) parts.push_back(p);
      cv::Mat canvas(frame.size_px, CV_8UC3, cv::Scalar(208, 208, 208));
      const std::string where = origin + ": classes." + oc.name + " '" + v.name + "'";
      if (const Status s = draw_parts(canvas, frame, parts, lib.layers, lib.palette); !s.ok())
        return Error{where + ": " + s.error().message};
      const auto measured = measure_image_features(canvas, px, colours);
      if (!measured) return Error{where + ": its drawing cannot be measured"};
      v.descriptor = measured->of(*oc.image);
      for (double d : v.descriptor)
        if (!std::isfinite(d)) return Error{where + ": its drawing leaves a feature unmeasured"};
    }
    oc.relative = oc.variants.front().name == "none";
    if (oc.relative) {
      const std::vector<double> none = oc.variants.front().descriptor;
      for (Variant& v : oc.variants)
        for (std::size_t i = 0; i < v.descriptor.size(); ++i) v.descriptor[i] -= none[i];
    }
  }
  return Status::success();
}

}  // namespace

const Variant* OrganClass::find(std::string_view variant) const {
  for (const Variant& v : variants)
    if (v.name == variant) return &v;
  return nullptr;
}

const OrganClass& OrganLibrary::of(std::string_view organ_class) const {
  for (const OrganClass& c : classes)
    if (c.name == organ_class) return c;
  TOONFACE_CHECK(false, "OrganLibrary::of(): no class '" + std::string(organ_class) + "'");
  return classes.front();
}

Result<OrganLibrary> parse_organ_library(std::string_view json_text, const std::string& origin) {
  auto parsed = parse_json(json_text, origin);
  if (!parsed.ok()) return parsed.error();
  const json& j = parsed.value();
  if (const Status s = check_format(j, origin, kOrganLibraryFormat, kOrganLibraryVersion); !s.ok())
    return s.error();
  OrganLibrary lib;
  if (!j.contains("head") || !j["head"].is_object())
    return Error{origin + ": head: expected an object"};
  lib.head = j["head"];
  lib.parameters = j.value("parameters", json::object());
  if (!lib.parameters.is_object()) return Error{origin + ": parameters: expected an object"};
  if (!j.contains("layers") || !j["layers"].is_array() || j["layers"].empty())
    return Error{origin + ": layers: expected a list of layer names"};
  for (const json& l : j["layers"]) {
    if (!l.is_string()) return Error{origin + ": layers: expected a list of layer names"};
    lib.layers.push_back(l.get<std::string>());
  }
  if (!j.contains("palette") || !j["palette"].is_object())
    return Error{origin + ": palette: expected an object"};
  for (const auto& [key, value] : j["palette"].items()) {
    if (!valid_name(key) || !value.is_string() || !is_hex_colour(value.get<std::string>()))
      return Error{origin + ": palette." + key + ": expected \"#rrggbb\""};
    lib.palette[key] = value.get<std::string>();
  }
  auto base = parts_of(j, origin + ": base", lib.layers, lib.palette);
  if (!base.ok()) return base.error();
  lib.base_parts = base.value();

  // The canonical face: every landmark a variant does not draw.
  if (!j.contains("canonical_points") || !j["canonical_points"].is_array() ||
      j["canonical_points"].size() != kFacePointCount)
    return Error{origin + ": canonical_points: expected 68 [x, y] points"};
  FacePoints canonical;
  for (int i = 0; i < kFacePointCount; ++i) {
    const auto p = point_of(j["canonical_points"][i]);
    if (!p) return Error{origin + ": canonical_points[" + std::to_string(i) + "]: expected [x, y]"};
    canonical[i] = *p;
  }

  if (!j.contains("classes") || !j["classes"].is_object())
    return Error{origin + ": classes: expected an object"};
  for (const auto& [key, value] : j["classes"].items())
    if (std::find(kOrganClasses.begin(), kOrganClasses.end(), key) == kOrganClasses.end())
      return Error{origin + ": classes." + key + ": not an organ class"};
  for (std::string_view class_name : kOrganClasses) {
    const std::string cname(class_name);
    const auto it = j["classes"].find(cname);
    if (it == j["classes"].end() || !it->is_array() || it->size() < 2)
      return Error{origin + ": classes." + cname + ": expected a list of at least 2 variants"};
    OrganClass oc;
    oc.name = cname;
    oc.organ = organ_from_name(cname);
    oc.image = image_class_from_name(cname);
    std::set<std::string> names;
    for (std::size_t k = 0; k < it->size(); ++k) {
      const json& v = (*it)[k];
      std::string where = origin + ": classes." + cname + "[" + std::to_string(k) + "]";
      if (!v.is_object() || !v.contains("name") || !v["name"].is_string() ||
          !valid_name(v["name"].get<std::string>()))
        return Error{where + ": name: expected lower_case_with_underscores"};
      Variant variant;
      variant.name = v["name"].get<std::string>();
      where += " '" + variant.name + "'";
      if (!names.insert(variant.name).second)
        return Error{where + ": a second variant of this name"};
      variant.label = v.value("label", variant.name);
      auto parts = parts_of(v, where, lib.layers, lib.palette);
      if (!parts.ok()) return parts.error();
      variant.parts = parts.value();
      if (oc.organ) {
        const std::span<const int> wanted = organ_points(*oc.organ);
        if (!v.contains("points") || !v["points"].is_array() || v["points"].size() != wanted.size())
          return Error{where + ": points: expected the " + std::to_string(wanted.size()) +
                       " landmark points of " + cname + " as [index, x, y]"};
        FacePoints points = canonical;
        std::set<int> seen;
        for (const json& p : v["points"]) {
          if (!p.is_array() || p.size() != 3 || !p[0].is_number_integer())
            return Error{where + ": points: expected [index, x, y]"};
          const int index = p[0].get<int>();
          const auto xy = point_of(json::array({p[1], p[2]}));
          if (std::find(wanted.begin(), wanted.end(), index) == wanted.end() ||
              !seen.insert(index).second || !xy)
            return Error{where + ": points: point " + p.dump() + " is not one of " + cname +
                         "'s, or twice"};
          points[index] = *xy;
        }
        auto d = describe(*oc.organ, points);
        if (!d)
          return Error{where + ": points: they cannot be measured (eyes on top of each other?)"};
        variant.descriptor = std::move(*d);
      }
      oc.variants.push_back(std::move(variant));
    }
    if (oc.organ) oc.spread = spread_of(oc.variants);
    lib.classes.push_back(std::move(oc));
  }
  if (const Status s = measure_drawings(lib, canonical, origin); !s.ok()) return s.error();
  return lib;
}

Result<OrganLibrary> load_organ_library(const std::string& path) {
  auto text = read_regular_file(path, kMaxRigBytes, "organ library");
  if (!text.ok()) return text.error();
  return parse_organ_library(text.value(), path);
}

}  // namespace toonface::portrait
