#include "daemon/config.hpp"

#include <gtest/gtest.h>

namespace toonface::daemon {
namespace {

// A config whose model paths exist on every machine the tests run on.
std::string valid_toml(const std::string& extra_output = "") {
  return R"(
[input]
source = "clip.mp4"
[output]
targets = ["out.mp4"]
)" + extra_output +
         R"(
[tracker]
shape_model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat"
pose_model = ")" +
         std::string(TOONFACE_SOURCE_DIR) + R"(/models/pose_geometric.json"
)";
}

TEST(Config, ShippedDefaultConfigIsValid) {
  auto loaded = load_config(std::string(TOONFACE_SOURCE_DIR) + "/config/toonface.toml");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded.value().config.output.fps, 30);
  EXPECT_TRUE(loaded.value().adjustments.empty());
}

TEST(Config, ParsesValuesAndResolvesRelativePaths) {
  auto loaded = parse_config(valid_toml("fps = 25\nwidth = 1280\nheight = 720"), "t.toml", "/base");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const Config& c = loaded.value().config;
  EXPECT_EQ(c.output.fps, 25);
  EXPECT_EQ(c.output.width_px, 1280);
  EXPECT_EQ(c.input.source, "/base/clip.mp4");
  EXPECT_EQ(c.output.targets.at(0), "/base/out.mp4");
}

TEST(Config, OddSizeIsAdjustedAndReported) {
  auto loaded = parse_config(valid_toml("width = 641"), "t.toml", "/base");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded.value().config.output.width_px, 640);
  ASSERT_EQ(loaded.value().adjustments.size(), 1u);
  EXPECT_NE(loaded.value().adjustments[0].find("output.width"), std::string::npos);
}

struct BadCase {
  std::string toml;
  std::string expected_in_message;
};

class ConfigErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(ConfigErrors, NamesFileAndKeyOnOneLine) {
  auto loaded = parse_config(GetParam().toml, "broken.toml", "/base");
  ASSERT_FALSE(loaded.ok());
  const std::string& message = loaded.error().message;
  EXPECT_EQ(message.rfind("broken.toml", 0), 0u) << message;
  EXPECT_NE(message.find(GetParam().expected_in_message), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ConfigErrors,
    ::testing::Values(
        BadCase{"[output\ntargets = 1", "broken.toml:1"},
        BadCase{valid_toml("fps = \"thirty\""), "output.fps: expected an integer"},
        BadCase{valid_toml("fps = 0"), "output.fps"},
        BadCase{valid_toml("framerate = 30"), "output.framerate: unknown key"},
        BadCase{valid_toml("v4l2_format = \"rgb\""), "output.v4l2_format"},
        BadCase{"[input]\nsource = \"a.mp4\"\n[output]\ntargets = []\n", "output.targets"},
        BadCase{R"([input]
source = "a.mp4"
[output]
targets = ["rtp://127.0.0.1:5004"]
)",
                "output.sdp"},
        BadCase{valid_toml() + "[avatar]\nbackground = [1, 2, 3]\n", "avatar.background"},
        BadCase{valid_toml() + "[log]\nlevel = \"loud\"\n", "log.level"},
        BadCase{valid_toml() + "[camera]\nx = 1\n", "camera: unknown section"},
        BadCase{R"([input]
source = "a.mp4"
[output]
targets = ["o.mp4"]
[tracker]
pose_model = "/nonexistent/pose.json"
)",
                "tracker.pose_model: /nonexistent/pose.json: no such file"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      return "case" + std::to_string(info.index);
    });

TEST(Config, MissingFileIsAnError) {
  auto loaded = load_config("/nonexistent/toonface.toml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().message.find("/nonexistent/toonface.toml"), std::string::npos);
}

}  // namespace
}  // namespace toonface::daemon
