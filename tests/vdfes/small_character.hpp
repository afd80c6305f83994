// A small character for the VDFES tests: a template of five components
// (skull, a mirrored pair of eyes, an extruded nose, a mouth curve) and its
// sketches written as SVG text.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "avatar/vdfes/build/character.hpp"

namespace toonface::testing::vdfes {

using json = nlohmann::json;
using toonface::vdfes::CharacterTemplate;
using toonface::vdfes::parse_template;

inline json small_template() {
  return json::parse(R"({
    "format": "toonface-vdfes-template", "version": 1, "character": "blob",
    "bounding_box": {"min": [-1, -1, -0.5], "max": [1, 1, 0.5]},
    "symmetric": true,
    "grid": {"latitudes_deg": [0], "longitudes_deg": [-90, 0, 90]},
    "sets": [{"name": "neutral", "svg": "neutral.svg", "views": "grid"},
             {"name": "blink_l", "svg": "blink_l.svg", "views": "front_side", "changes": ["eye_l"]}],
    "components": [
      {"name": "skull", "type": "closed", "strokes": ["silhouette"], "depth": "inflate",
       "anchors": "extremes", "colour": "#ffddbd", "solver": {"iterations": 8}},
      {"name": "eye_l", "type": "patch", "parent": "skull", "strokes": ["outline"],
       "depth": "surface", "anchors": "extremes", "mirror": "eye_r", "colour": "#ffffff"},
      {"name": "eye_r", "type": "patch", "parent": "skull", "strokes": ["outline"],
       "depth": "mirror", "anchors": "extremes", "mirror": "eye_l", "colour": "#ffffff"},
      {"name": "nose", "type": "extrude", "parent": "skull", "strokes": ["base", "profile"],
       "depth": "profile", "anchors": "ends", "colour": "#f0c0a0"},
      {"name": "mouth", "type": "curve", "parent": "skull", "strokes": ["curve"],
       "depth": "surface", "anchors": "ends", "colour": "#a02c3c"}
    ]})");
}

inline CharacterTemplate character(const json& t = small_template()) {
  auto parsed = parse_template(t.dump(), "template.json");
  EXPECT_TRUE(parsed.ok()) << parsed.error().message;
  return parsed.ok() ? *parsed : CharacterTemplate{};
}

// A view layer: the box over x, y in 0..100 (the projected bounding box),
// then the strokes given (label -> path data).
inline std::string layer(const std::string& label,
                         const std::map<std::string, std::string>& strokes, bool box = true) {
  std::string out = "<g inkscape:groupmode=\"layer\" inkscape:label=\"" + label + "\">";
  if (box) out += R"(<rect inkscape:label="box" x="0" y="0" width="100" height="100"/>)";
  for (const auto& [l, d] : strokes) out += "<path inkscape:label=\"" + l + "\" d=\"" + d + "\"/>";
  return out + "</g>";
}

inline std::string svg(const std::string& layers) {
  return R"(<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape">)" +
         layers + "</svg>";
}

inline const std::map<std::string, std::string> kFront{
    {"skull.silhouette", "M 10 50 A 40 40 0 0 1 90 50 A 40 40 0 0 1 10 50 Z"},
    {"eye_l.outline", "M 30 40 h 10 v 5 h -10 Z"},
    {"eye_r.outline", "M 60 40 h 10 v 5 h -10 Z"},
    {"nose.base", "M 45 55 h 10 l -5 5 Z"},
    {"mouth.curve", "M 35 70 Q 50 78 65 70"}};
inline const std::map<std::string, std::string> kSide{
    {"skull.silhouette", "M 20 50 A 30 40 0 0 1 80 50 A 30 40 0 0 1 20 50 Z"},
    {"eye_l.outline", "M 70 40 h 5 v 5 h -5 Z"},
    {"nose.profile", "M 80 50 l 8 8 l -8 2"}};

inline std::string neutral(const std::map<std::string, std::string>& front = kFront,
                           const std::map<std::string, std::string>& side = kSide) {
  return svg(layer("lat=0 lon=0", front) + layer("lat=0 lon=90", side));
}

}  // namespace toonface::testing::vdfes
