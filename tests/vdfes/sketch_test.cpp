// A character's template and sketches (avatar/vdfes/build/character.hpp,
// sketch.hpp): read, aligned to head units, and every malformed input one
// line naming the file, layer, stroke and problem.
#include "avatar/vdfes/build/sketch.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/support/data_dir.hpp"
#include "tests/vdfes/small_character.hpp"

namespace toonface::vdfes {
namespace {

using json = nlohmann::json;
using namespace testing::vdfes;

Result<SketchSet> check(const std::string& text, int set = 0,
                        const CharacterTemplate& c = character()) {
  auto doc = parse_svg(text, "neutral.svg");
  if (!doc.ok()) return doc.error();
  return check_sketch_set(c, c.sets[static_cast<std::size_t>(set)], *doc, "neutral.svg");
}

std::string error_of(const std::string& text, int set = 0) {
  auto r = check(text, set);
  EXPECT_FALSE(r.ok());
  if (r.ok()) return {};
  EXPECT_EQ(r.error().message.find('\n'), std::string::npos);
  return r.error().message;
}

TEST(VdfesTemplate, TheViewsASetDrawsFollowTheGridAndSymmetry) {
  const CharacterTemplate c = character();
  EXPECT_EQ(c.views_of(c.sets[0]), (std::vector<View>{{0, 0}, {0, 90}}));  // lon >= 0
  EXPECT_EQ(c.views_of(c.sets[1]), (std::vector<View>{{0, 0}, {0, 90}}));
  json t = small_template();
  t["symmetric"] = false;
  t["grid"] = {{"latitudes_deg", {-30, 0, 30}}, {"longitudes_deg", {-90, 0, 45, 90}}};
  const CharacterTemplate a = character(t);
  EXPECT_EQ(a.views_of(a.sets[0]).size(), 12u);
  EXPECT_EQ(a.views_of(a.sets[1]), (std::vector<View>{{0, 0}, {0, 90}, {0, -90}}));
  EXPECT_EQ(c.find("eye_l")->mirror, "eye_r");
  EXPECT_DOUBLE_EQ(c.find("mouth")->colour[0], 0xa0 / 255.0);
}

TEST(VdfesTemplate, EveryMalformedTemplateIsOneLineNamingTheKey) {
  const auto error_of_template = [](const std::function<void(json&)>& change) {
    json t = small_template();
    change(t);
    auto parsed = parse_template(t.dump(), "template.json");
    EXPECT_FALSE(parsed.ok()) << t.dump();
    return parsed.ok() ? std::string() : parsed.error().message;
  };
  const std::vector<std::pair<std::function<void(json&)>, std::string>> cases = {
      {[](json& t) { t["version"] = 2; },
       "template.json: version 2, this toonface reads version 1"},
      {[](json& t) { t["format"] = "toonface-rig"; }, "not a toonface-vdfes-template file"},
      {[](json& t) { t["colour"] = 1; }, "template.json: unknown key 'colour'"},
      {[](json& t) { t["components"][1]["type"] = "blob"; },
       "type: 'blob' is not one of closed, patch, extrude, curve"},
      {[](json& t) {
         t["components"][1]["strokes"] = {"outline", "shine"};
       },
       "'shine' is not a stroke role"},
      {[](json& t) { t["components"][3]["strokes"] = {"base"}; },
       "an extruded component needs 'base' and 'profile' strokes"},
      {[](json& t) { t["components"][1]["parent"] = "hair"; },
       "component 'eye_l': parent 'hair' is not an earlier component"},
      {[](json& t) { t["components"][2]["mirror"] = "nose"; },
       "component 'eye_l': mirror 'eye_r' does not name it back"},
      {[](json& t) { t["components"][1]["depth"] = "inflate"; },
       "a closed component is inflated, and only a closed one"},
      {[](json& t) { t["components"][1]["colour"] = "white"; }, "expected a colour as #rrggbb"},
      {[](json& t) {
         t["grid"]["longitudes_deg"] = {-45, 0, 45};
       },
       "the front (0, 0) and side (0, 90) views must be key views"},
      {[](json& t) {
         t["grid"]["longitudes_deg"] = {0, 45, 90};
       },
       "a symmetric character's grid is symmetric"},
      {[](json& t) {
         t["grid"]["latitudes_deg"] = {30, 0};
       },
       "expected ascending angles"},
      {[](json& t) { std::swap(t["sets"][0], t["sets"][1]); },
       "the first set is \"neutral\", drawn at every key view"},
      {[](json& t) { t["sets"][1]["svg"] = "../x.svg"; }, "expected a file name"},
      {[](json& t) { t["sets"][1]["changes"] = {"tail"}; }, "\"tail\" is not a component"},
      {[](json& t) { t["components"][0]["solver"]["iterations"] = 0; },
       "expected an integer 1..100"},
      {[](json& t) { t["bounding_box"]["max"][1] = -2; }, "max must exceed min"},
  };
  for (const auto& [change, part] : cases) {
    const std::string message = error_of_template(change);
    EXPECT_NE(message.find(part), std::string::npos) << "want '" << part << "', got: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  EXPECT_FALSE(parse_template("{", "template.json").ok());
}

TEST(VdfesSketch, StrokesAreMappedOntoTheBoundingBoxProjectedAtTheirView) {
  auto set = check(neutral());
  ASSERT_TRUE(set.ok()) << set.error().message;
  ASSERT_EQ(set->views.size(), 2u);
  const SketchView& front = *set->at({0, 0});
  const SketchView& side = *set->at({0, 90});
  // Front: x spans the box's x (-1..1), y its y (1 at the top: SVG y runs down).
  const Stroke* base = front.find("nose", "base");
  ASSERT_NE(base, nullptr);
  EXPECT_TRUE(base->closed);
  ASSERT_EQ(base->points.size(), 3u);
  EXPECT_NEAR(base->points[0].x, -0.1, 1e-12);
  EXPECT_NEAR(base->points[0].y, -0.1, 1e-12);
  // Side (yaw 90): the box's depth (-0.5..0.5) across the drawing.
  const Stroke* profile = side.find("nose", "profile");
  ASSERT_NE(profile, nullptr);
  EXPECT_FALSE(profile->closed);
  EXPECT_NEAR(profile->points[0].x, -0.5 + 0.8, 1e-12);
  EXPECT_NEAR(profile->points[0].y, 0.0, 1e-12);
  const Rect2 box = projected_box(character(), {0, 90});
  EXPECT_NEAR(box.x1 - box.x0, 1.0, 1e-12);
  EXPECT_NEAR(box.y1 - box.y0, 2.0, 1e-12);
  // A loop drawn as an open path whose ends meet is taken as closed.
  auto open_ends = kFront;
  open_ends["eye_l.outline"] = "M 30 40 h 10 v 5 h -10 v -5";
  auto read = check(neutral(open_ends));
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->at({0, 0})->find("eye_l", "outline")->points.size(), 4u);
  // A reference layer ('#') is left out.
  EXPECT_TRUE(check(svg(layer("lat=0 lon=0", kFront) + layer("lat=0 lon=90", kSide) +
                        layer("#scan", {{"whatever", "M 0 0 L 9 9"}}, false)))
                  .ok());
}

TEST(VdfesSketch, EveryMalformedSketchIsOneLineNamingFileLayerStrokeAndProblem) {
  auto with = [](const std::string& label, const std::string& d) {
    auto f = kFront;
    f[label] = d;
    return neutral(f);
  };
  auto without = [](const std::string& label) {
    auto f = kFront;
    f.erase(label);
    return neutral(f);
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with("tail.outline", "M 0 0 L 5 5 L 0 5 Z"),
       "neutral.svg: layer 'lat=0 lon=0': path 'tail.outline': unknown label: no component "
       "'tail' (skull, eye_l, eye_r, nose, mouth)"},
      {with("eye_l.pupil", "M 0 0 L 5 5 L 0 5 Z"),
       "neutral.svg: layer 'lat=0 lon=0': path 'eye_l.pupil': unknown label: component "
       "'eye_l' has no stroke 'pupil' (outline)"},
      {with("path123", "M 0 0 L 5 5"),
       "neutral.svg: layer 'lat=0 lon=0': path 'path123': not labelled 'component.role'"},
      {with("eye_l.outline", "M 30 40 L 40 45 L 40 40 L 30 45 Z"),
       "neutral.svg: layer 'lat=0 lon=0': path 'eye_l.outline': the loop crosses itself"},
      {with("eye_l.outline", "M 30 40 h 10 v 5"),
       "neutral.svg: layer 'lat=0 lon=0': path 'eye_l.outline': a 'outline' is a closed loop"},
      {with("mouth.curve", "M 35 70 L 50 78 L 65 70 Z"),
       "path 'mouth.curve': a 'curve' is an open curve, not a loop"},
      {svg(layer("lat=0 lon=0", kFront)),
       "neutral.svg: missing view 'lat=0 lon=90' of set 'neutral' (a layer labelled so)"},
      {svg(layer("lat=0 lon=0", kFront, false) + layer("lat=0 lon=90", kSide)),
       "neutral.svg: layer 'lat=0 lon=0': no bounding-box rectangle (a rect labelled 'box')"},
      {svg(layer("lat=0 lon=0", kFront) + layer("lat=0 lon=90", kSide) +
           layer("lat=0 lon=-90", kSide)),
       "neutral.svg: layer 'lat=0 lon=-90': not a key view of set 'neutral'"},
      {svg(layer("lat=0 lon=0", kFront) + layer("lat=0 lon=90", kSide) + layer("front", kSide)),
       "neutral.svg: layer 'front': not a view: label it 'lat=A lon=B' (degrees)"},
      {svg(layer("lat=0 lon=0", kFront) + layer("lat=0 lon=90", kSide) +
           layer("lat=0 lon=0", kFront)),
       "neutral.svg: layer 'lat=0 lon=0': the view is drawn twice"},
      {without("mouth.curve"),
       "neutral.svg: 'mouth.curve' is not drawn in the front view ('lat=0 lon=0')"},
      {neutral(kFront, {{"eye_l.outline", "M 70 40 h 5 v 5 h -5 Z"},
                        {"nose.profile", "M 80 50 l 8 8 l -8 2"}}),
       "neutral.svg: 'skull.silhouette' is not drawn in the side view ('lat=0 lon=90')"},
      {svg(std::string(R"(<g inkscape:groupmode="layer" inkscape:label="lat=0 lon=0">)") +
           R"svg(<rect inkscape:label="box" x="0" y="0" width="100" height="100" transform="rotate(10)"/></g>)svg" +
           layer("lat=0 lon=90", kSide)),
       "neutral.svg: layer 'lat=0 lon=0': the 'box' is not an axis-aligned rectangle"},
  };
  for (const auto& [text, part] : cases) {
    const std::string message = error_of(text);
    EXPECT_NE(message.find(part), std::string::npos) << "want '" << part << "', got: " << message;
  }
  // A set of one component's changes names a stroke of another.
  const std::string blink =
      svg(layer("lat=0 lon=0", {{"mouth.curve", "M 35 70 L 65 70"}}) + layer("lat=0 lon=90", {}));
  EXPECT_NE(error_of(blink, 1).find("path 'mouth.curve': set 'blink_l' changes only its own "
                                    "components"),
            std::string::npos);
  // ... and its own component alone is fine; it needs no other stroke.
  EXPECT_TRUE(check(svg(layer("lat=0 lon=0", {{"eye_l.outline", "M 30 42 h 10 v 1 h -10 Z"}}) +
                        layer("lat=0 lon=90", {})),
                    1)
                  .ok());
}

TEST(VdfesSketch, ACharacterFolderIsReadWithEverySetAndAMissingFileIsNamed) {
  const auto dir = std::filesystem::path(testing::binary_dir()) / "vdfes_sketch_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "template.json") << small_template().dump(2);
  std::ofstream(dir / "neutral.svg") << neutral();
  auto missing = read_sketches(dir.string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("blink_l.svg: cannot read the SVG file"),
            std::string::npos)
      << missing.error().message;
  std::ofstream(dir / "blink_l.svg")
      << svg(layer("lat=0 lon=0", {{"eye_l.outline", "M 30 42 h 10 v 1 h -10 Z"}}) +
             layer("lat=0 lon=90", {}));
  auto read = read_sketches(dir.string());
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read->sets.size(), 2u);
  EXPECT_EQ(read->sets[1].name, "blink_l");
  EXPECT_EQ(read->character.name, "blob");
  std::filesystem::remove_all(dir);
}

TEST(VdfesSketch, SelfCrossingTellsAFigureEightFromASquare) {
  EXPECT_FALSE(self_crossing({{0, 0}, {1, 0}, {1, 1}, {0, 1}}));
  EXPECT_TRUE(self_crossing({{0, 0}, {1, 1}, {1, 0}, {0, 1}}));
  EXPECT_FALSE(self_crossing({{0, 0}, {2, 0}, {2, 2}, {1, 1}, {0, 2}}));  // concave
}

}  // namespace
}  // namespace toonface::vdfes
