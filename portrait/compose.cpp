#include "portrait/compose.hpp"

#include <algorithm>

#include "common/check.hpp"
#include "portrait/colours.hpp"

namespace toonface::portrait {
namespace {

using json = nlohmann::json;

json with_colours(const json& j, const Colours& colours) {
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (!s.empty() && s[0] == '$') {
      const auto it = colours.find(s.substr(1));
      TOONFACE_CHECK(it != colours.end(), "compose_rig(): colour " + s + " has no value");
      return it->second;
    }
    return j;
  }
  if (j.is_array()) {
    json out = json::array();
    for (const json& item : j) out.push_back(with_colours(item, colours));
    return out;
  }
  if (j.is_object()) {
    json out = json::object();
    for (const auto& [key, value] : j.items()) out[key] = with_colours(value, colours);
    return out;
  }
  return j;
}

}  // namespace

Status check_colours(const OrganLibrary& library, const Colours& colours) {
  for (const auto& [key, value] : colours) {
    if (!library.palette.contains(key)) {
      std::string all;
      for (const auto& [k, v] : library.palette) all += (all.empty() ? "" : ", ") + k;
      return Error{"'" + key + "' is not a portrait colour (" + all + ")"};
    }
    if (!is_hex_colour(value))
      return Error{key + " = '" + value + "': expected a colour as #rrggbb"};
  }
  return Status::success();
}

nlohmann::ordered_json compose_rig(const OrganLibrary& library,
                                   const std::vector<OrganChoice>& choices, const Colours& colours,
                                   const std::string& name) {
  TOONFACE_CHECK(choices.size() == library.classes.size(), "compose_rig(): one choice per class");
  Colours all = library.palette;
  for (const auto& [key, value] : colours) all[key] = value;

  // (layer index, part) in library order: base parts, then each class's.
  std::vector<std::pair<std::size_t, json>> parts;
  std::map<std::string, std::size_t> layer_of_part;
  auto add = [&](const json& list) {
    for (const json& part : list) {
      const std::string part_name = part["name"].get<std::string>();
      std::size_t layer = 0;
      if (part.contains("mirror_of")) {
        layer = layer_of_part.at(part["mirror_of"].get<std::string>());
      } else {
        const auto it = std::find(library.layers.begin(), library.layers.end(),
                                  part["layer"].get<std::string>());
        layer = static_cast<std::size_t>(it - library.layers.begin());
      }
      layer_of_part[part_name] = layer;
      parts.emplace_back(layer, with_colours(part, all));
    }
  };
  add(library.base_parts);
  std::string made_of;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    const OrganClass& oc = library.classes[i];
    TOONFACE_CHECK(choices[i].organ_class == oc.name,
                   "compose_rig(): choices out of library order");
    const Variant* v = oc.find(choices[i].variant);
    TOONFACE_CHECK(v != nullptr,
                   "compose_rig(): no variant '" + choices[i].variant + "' of " + oc.name);
    add(v->parts);
    made_of += (made_of.empty() ? "" : ", ") + oc.name + "=" + v->name;
  }
  std::stable_sort(parts.begin(), parts.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });

  nlohmann::ordered_json rig;
  rig["format"] = "toonface-rig";
  rig["version"] = 1;
  rig["name"] = name;
  rig["comment"] =
      "A portrait composed by toonface portrait from the organ library: " + made_of + ".";
  rig["head"] = library.head;
  rig["parameters"] = library.parameters;
  rig["parts"] = nlohmann::ordered_json::array();
  for (auto& [layer, part] : parts) rig["parts"].push_back(nlohmann::ordered_json(part));
  return rig;
}

}  // namespace toonface::portrait
