// The rig loader: the shipped rigs load, and every kind of broken rig file
// gives a one-line error naming the file, the part and the problem.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "avatar/rig.hpp"
#include "tests/support/process.hpp"

namespace toonface::avatar {
namespace {

// A minimal valid rig with `parts` spliced in.
std::string rig_with(const std::string& parts, const std::string& head = R"("version": 1)") {
  return R"({"format": "toonface-rig", )" + head + R"(, "name": "t", "parts": [)" + parts + "]}";
}

const std::string kDisc =
    R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}}, "fill": "#ff0000"})";

struct Broken {
  const char* what;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message
};

class BrokenRig : public ::testing::TestWithParam<Broken> {};

TEST_P(BrokenRig, GivesTheRightMessage) {
  const Broken& b = GetParam();
  auto rig = parse_rig(b.text, "broken.json");
  ASSERT_FALSE(rig.ok()) << b.what;
  const std::string& message = rig.error().message;
  EXPECT_EQ(message.rfind("broken.json: ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const auto& s : b.expected) EXPECT_NE(message.find(s), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    EachKind, BrokenRig,
    ::testing::Values(
        Broken{"not json", "{\"format\": ", {"not valid JSON"}},
        Broken{
            "wrong format", R"({"format": "svg", "version": 1, "parts": []})", {"not a rig file"}},
        Broken{"version mismatch",
               rig_with(kDisc, R"("version": 2)"),
               {"version 2 is not supported", "version 1"}},
        Broken{"unknown top-level key",
               rig_with(kDisc, R"("version": 1, "colour": 3)"),
               {"unknown key 'colour'"}},
        Broken{"unknown parameter",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "#ff0000", "blendshapes": [{"param": "wiggle", "keys": [{"at": 1,
                 "translate": [0, 1]}]}]})"),
               {"part 'disc'", "unknown parameter 'wiggle'"}},
        Broken{"key outside the range",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "#ff0000", "blendshapes": [{"param": "smile", "keys": [{"at": 2,
                 "translate": [0, 1]}]}]})"),
               {"part 'disc'", "outside the range of 'smile'"}},
        Broken{"too few points",
               rig_with(R"({"name": "sliver", "shape": {"polygon": [[0, 0], [1, 0]]},
                 "fill": "#000000"})"),
               {"part 'sliver'", "bad mesh", "fewer than 3 points"}},
        Broken{"self-intersecting outline",
               rig_with(R"({"name": "bowtie", "shape": {"polygon": [[0, 0], [1, 1], [1, 0],
                 [0, 1]]}, "fill": "#000000"})"),
               {"part 'bowtie'", "bad mesh", "crosses itself"}},
        Broken{"offsets do not match B0",
               rig_with(R"({"name": "tri", "shape": {"polygon": [[0, 0], [1, 0], [0, 1]]},
                 "fill": "#000000", "blendshapes": [{"param": "smile", "keys": [{"at": 1,
                 "offsets": [[0, 0], [0, 1]]}]}]})"),
               {"part 'tri'", "bad mesh", "2 offsets for 3 vertices"}},
        Broken{"key shape with another vertex count",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2],
                 "samples": 16}}, "fill": "#ff0000", "blendshapes": [{"param": "smile",
                 "keys": [{"at": 1, "shape": {"samples": 20}}]}]})"),
               {"part 'disc'", "20 vertices, B0 has 16"}},
        Broken{"a count no int holds",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2],
                 "samples": 1e8}}, "fill": "#ff0000"})"),
               {"part 'disc'", "samples", "out of range"}},
        Broken{"a number beyond any rig's",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2],
                 "samples": 1e300}}, "fill": "#ff0000"})"),
               {"number 1e+300 is beyond"}},
        // A const operator[] of the missing "linear": undefined behaviour.
        Broken{"an empty fill object",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": {}})"),
               {"part 'disc': fill: missing 'linear'"}},
        Broken{"a gradient without its fields",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": {"linear": {}}})"),
               {"part 'disc': fill linear: from: expected [x, y]"}},
        Broken{"a fill that is neither",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": [1, 2]})"),
               {"part 'disc'", "expected a colour"}},
        Broken{"a stroke that is not an object",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "stroke": 3})"),
               {"part 'disc': stroke: expected an object"}},
        Broken{"an opacity without keys",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "#ff0000", "opacity": {"param": "smile"}})"),
               {"part 'disc': opacity: needs keys"}},
        Broken{"a part that is not an object", rig_with("3"), {"each part must be an object"}},
        Broken{"a shape that is not an object",
               rig_with(R"({"name": "disc", "shape": [1], "fill": "#ff0000"})"),
               {"part 'disc': shape: a shape is one of"}},
        Broken{"a head that is not an object",
               rig_with(kDisc, R"("version": 1, "head": 7)"),
               {"head: expected an object"}},
        Broken{"parameters that are not objects",
               rig_with(kDisc, R"("version": 1, "parameters": {"smile": 1})"),
               {"parameter 'smile': expected an object"}},
        // Copying and merging recurse once per level: the stack overflowed.
        Broken{"nesting 100000 deep",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "#ff0000", "comment": )" +
                        std::string(100000, '[') + std::string(100000, ']') + "}"),
               {"nested deeper than 64 levels"}},
        Broken{"missing clip target",
               rig_with(kDisc + R"(, {"name": "iris", "shape": {"ellipse": {"radii": [0.1,
                 0.1]}}, "fill": "#0000ff", "clip": "eye_white"})"),
               {"part 'iris'", "clip target 'eye_white' does not exist"}},
        Broken{"clip cycle",
               rig_with(R"({"name": "a", "shape": {"ellipse": {"radii": [0.1, 0.1]}},
                 "fill": "#0000ff", "clip": "b"}, {"name": "b", "shape": {"ellipse":
                 {"radii": [0.1, 0.1]}}, "fill": "#0000ff", "clip": "a"})"),
               {"clip targets form a cycle"}},
        Broken{"bad colour",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "red"})"),
               {"part 'disc'", "bad colour 'red'"}},
        Broken{"unknown part key",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "#ff0000", "colour": "#00ff00"})"),
               {"part 'disc'", "unknown key 'colour'"}},
        Broken{"duplicate part", rig_with(kDisc + ", " + kDisc), {"part 'disc'", "duplicate"}},
        Broken{"mirror of nothing",
               rig_with(R"({"name": "ear_right", "mirror_of": "ear_left"})"),
               {"part 'ear_right'", "no earlier part 'ear_left'"}},
        Broken{"view on both axes",
               rig_with(R"({"name": "disc", "shape": {"ellipse": {"radii": [0.2, 0.2]}},
                 "fill": "#ff0000", "views": [{"yaw": 30, "pitch": 10}]})"),
               {"part 'disc'", "exactly one of 'yaw' or 'pitch'"}},
        Broken{"unknown shape",
               rig_with(R"({"name": "star", "shape": {"star": {}}, "fill": "#ff0000"})"),
               {"part 'star'", "unknown shape 'star'"}}));

TEST(RigLoader, ReportsAMissingFile) {
  auto rig = load_rig("/nonexistent/kid.json");
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.error().message,
            "/nonexistent/kid.json: cannot read the rig file: No such file or directory");
}

// /dev/zero was read for ever, a FIFO blocked the open, a folder read as
// an empty file.
TEST(RigLoader, OnlyARegularFile) {
  const toonface::testing::TempDir dir;
  const std::string fifo = dir / "rig.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& [path, kind] :
       std::vector<std::pair<std::string, std::string>>{{"/dev/zero", "a character device"},
                                                        {fifo, "a FIFO"},
                                                        {dir.path().string(), "a folder"}}) {
    auto rig = load_rig(path);
    ASSERT_FALSE(rig.ok()) << path;
    EXPECT_EQ(rig.error().message, path + ": the rig file is " + kind + ", not a regular file");
  }
}

TEST(RigLoader, ShippedRigsLoadWithEveryFeatureInUse) {
  for (const char* name : {"kid", "cat"}) {
    auto rig = load_rig(builtin_rig_path(name));
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    int clipped = 0, blended = 0, viewed = 0, gradients = 0;
    for (const Part& p : rig->parts) {
      clipped += p.clip >= 0;
      blended += !p.blendshapes.empty();
      viewed += p.yaw_keys.size() > 1 || p.pitch_keys.size() > 1;
      gradients +=
          p.colours.front().r != p.colours.back().r || p.colours.front().g != p.colours.back().g;
      EXPECT_EQ(p.triangles.size(), 3 * p.aa_edges.size()) << p.name;
    }
    EXPECT_GE(rig->parts.size(), 25u) << name;
    EXPECT_GT(clipped, 3) << name;
    EXPECT_GT(blended, 10) << name;
    EXPECT_GT(viewed, 2) << name;
    EXPECT_GT(gradients, 1) << name;
    EXPECT_GT(rig->params.size(), static_cast<std::size_t>(kStandardParamCount)) << name;
  }
}

TEST(RigLoader, MirrorSwapsSidesAndFlipsGeometry) {
  auto rig =
      parse_rig(rig_with(R"({"name": "ear_left", "shape": {"polygon": [[0, 0], [0.2, 0], [0, 0.3]]},
        "anchor": [-0.9, 0, -0.3], "fill": "#ff0000", "blendshapes": [{"param": "eye_open_l",
        "keys": [{"at": 0, "translate": [0.1, 0]}]}], "views": [{"yaw": 30, "offset": [0.05, 0]}]},
        {"name": "ear_right", "mirror_of": "ear_left"})"),
                "m.json");
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  const Part& right = rig->parts[1];
  EXPECT_EQ(right.anchor.x, 0.9);
  EXPECT_EQ(right.base[1].x, -0.2);
  EXPECT_EQ(right.blendshapes[0].param, kEyeOpenR);
  EXPECT_EQ(right.blendshapes[0].offsets[0][0].x, -0.1);  // the key at eye_open 0
  EXPECT_EQ(right.yaw_keys.front().angle_deg, -30);
  EXPECT_EQ(right.yaw_keys.front().offset.x, -0.05);
}

// tilt_deg turns a generated shape about the part's origin, and its key
// shapes with it (a tilted eye still blinks into its own outline).
TEST(RigLoader, ATiltedShapeIsTurnedAndItsKeysWithIt) {
  auto rig = parse_rig(rig_with(R"({"name": "eye", "shape": {"ellipse": {"radii": [0.2, 0.1],
        "samples": 16, "tilt_deg": 90}}, "fill": "#ffffff"},
        {"name": "lid", "shape": {"eyelid": {"eye_radii": [0.2, 0.1], "tilt_deg": 30}}, "fill": "#ffffff",
         "blendshapes": [{"param": "eye_open_l", "keys": [{"at": 0, "shape": {"open": 0}}]}]})"),
                       "t.json");
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  double max_x = 0, max_y = 0;
  for (const Vec2& p : rig->parts[0].base)
    max_x = std::max(max_x, std::abs(p.x)), max_y = std::max(max_y, std::abs(p.y));
  EXPECT_NEAR(max_x, 0.1, 1e-9);  // the long axis is now vertical
  EXPECT_NEAR(max_y, 0.2, 1e-9);
  // The closed lid's key offsets, turned back by 30 degrees, have no
  // sideways part beyond the untilted lid's own.
  auto flat = parse_rig(rig_with(R"({"name": "lid", "shape": {"eyelid": {"eye_radii": [0.2, 0.1]}},
        "fill": "#ffffff", "blendshapes": [{"param": "eye_open_l", "keys": [{"at": 0, "shape": {"open": 0}}]}]})"),
                        "t.json");
  ASSERT_TRUE(flat.ok()) << flat.error().message;
  const auto& tilted = rig->parts[1].blendshapes[0].offsets[0];
  const auto& untilted = flat->parts[0].blendshapes[0].offsets[0];
  ASSERT_EQ(tilted.size(), untilted.size());
  const double a = -30 * 3.14159265358979 / 180;
  for (std::size_t i = 0; i < tilted.size(); ++i) {
    EXPECT_NEAR(std::cos(a) * tilted[i].x - std::sin(a) * tilted[i].y, untilted[i].x, 1e-9);
    EXPECT_NEAR(std::sin(a) * tilted[i].x + std::cos(a) * tilted[i].y, untilted[i].y, 1e-9);
  }
  auto bad = parse_rig(
      rig_with(R"({"name": "e", "shape": {"ellipse": {"radii": [0.2, 0.1], "tilt_deg": 120}},
        "fill": "#ffffff"})"),
      "t.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("tilt_deg must be within -90..90"), std::string::npos)
      << bad.error().message;
}

}  // namespace
}  // namespace toonface::avatar
