#include "daemon/config.hpp"

#include <gtest/gtest.h>

#include "avatar/mapper.hpp"
#include "daemon/assemble.hpp"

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
  // Its [avatar.map] tables spell out the defaults, key for key.
  const AvatarConfig& av = loaded.value().config.avatar;
  const AvatarConfig defaults;
  for (const auto& [got, want] : {std::pair{av.map.yaw, defaults.map.yaw},
                                  {av.map.pitch, defaults.map.pitch},
                                  {av.map.roll, defaults.map.roll},
                                  {av.map.smile, defaults.map.smile},
                                  {av.map.eye_open, defaults.map.eye_open},
                                  {av.map.brow, defaults.map.brow},
                                  {av.map.mouth_open, defaults.map.mouth_open}}) {
    EXPECT_EQ(got.gain, want.gain);
    EXPECT_EQ(got.dead_zone, want.dead_zone);
    EXPECT_EQ(got.curve, want.curve);
    EXPECT_EQ(got.min, want.min);
    EXPECT_EQ(got.max, want.max);
  }
  EXPECT_EQ(av.expression_min_cutoff_hz, defaults.expression_min_cutoff_hz);
  EXPECT_EQ(av.expression_beta, defaults.expression_beta);
}

// The shipped file's values are the defaults: a file that leaves out
// [output] writes to the virtual camera it documents, and a replay --config
// holding only [avatar] settings is valid.
TEST(Config, LeftOutKeysTakeTheShippedFilesValues) {
  auto shipped = load_config(std::string(TOONFACE_SOURCE_DIR) + "/config/toonface.toml");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  auto sparse = parse_config("[avatar]\ncalibrate_s = 0.0\n", "sparse.toml", "/tmp");
  ASSERT_TRUE(sparse.ok()) << sparse.error().message;
  EXPECT_EQ(sparse.value().config.output.targets, shipped.value().config.output.targets);
  EXPECT_EQ(sparse.value().config.input.source, shipped.value().config.input.source);
  EXPECT_EQ(sparse.value().config.avatar.calibrate_s, 0.0);
}

// [avatar] with its map: what the file says reaches the mapper and changes
// what the rig shows.
TEST(Config, AvatarMapSmoothingAndTimesReachTheMapper) {
  auto loaded = parse_config(valid_toml() + R"(
[avatar]
calibrate_s = 0.5
lost_ease_s = 1.25
expression_min_cutoff_hz = 2.5
expression_beta = 7
[avatar.map]
mouth_open = { curve = 2 }
[avatar.map.yaw]
gain = 2
dead_zone_deg = 3
max_deg = 10
[avatar.map.eye_open]
gain = 2.0
)",
                             "t.toml", "/base");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  const avatar::MapperSettings s = mapper_settings(loaded.value().config.avatar);
  EXPECT_EQ(s.calibrate_s, 0.5);
  EXPECT_EQ(s.lost_ease_s, 1.25);
  EXPECT_EQ(s.expression_filter.min_cutoff_hz, 2.5);
  EXPECT_EQ(s.expression_filter.beta, 7);
  EXPECT_EQ(s.yaw.min, -90);  // absent keys keep their defaults
  EXPECT_EQ(s.pitch.gain, 1);

  // Each first sample passes the filters as is, so the map alone shows.
  auto first_frame = [&](double yaw_deg, double mouth_open, double eye_open) {
    avatar::MapperSettings instant = s;
    instant.follow_s = 0;
    instant.found_ease_s = 0;
    instant.auto_blink = false;
    avatar::Mapper mapper(instant);
    avatar::Performance p;
    p.tracked = true;
    p.sample = 0;
    p.yaw_deg = yaw_deg;
    p.mouth_open = mouth_open;
    p.eye_open_left = p.eye_open_right = eye_open;
    return mapper.update(p, 1.0 / 30);
  };
  EXPECT_NEAR(first_frame(5, 0, 1).yaw_deg, 4, 1e-9);      // (5 - 3) * 2
  EXPECT_NEAR(first_frame(2.5, 0, 1).yaw_deg, 0, 1e-9);    // dead zone
  EXPECT_NEAR(first_frame(30, 0, 1).yaw_deg, 10, 1e-9);    // max_deg
  EXPECT_NEAR(first_frame(-30, 0, 1).yaw_deg, -40, 1e-9);  // min_deg -90, then the rig's 40
  EXPECT_NEAR(first_frame(0, 0.5, 1).mouth_open, 0.25, 1e-9);
  EXPECT_NEAR(first_frame(0, 0, 0.8).eye_open_left, 0.6, 1e-9);  // closing 0.2 doubled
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

// An old config that still sets the fixed detection scale loads, says the
// key is ignored, and searches down to min_face_px.
TEST(Config, TheOldDetectScaleIsIgnoredWithAWarning) {
  auto loaded =
      parse_config(valid_toml() + "detect_scale = 0.5\nmin_face_px = 60\n", "t.toml", "/base");
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  ASSERT_EQ(loaded.value().adjustments.size(), 1u);
  EXPECT_NE(loaded.value().adjustments[0].find("tracker.detect_scale: no longer used"),
            std::string::npos)
      << loaded.value().adjustments[0];
  EXPECT_EQ(loaded.value().config.tracker.min_face_px, 60);
  EXPECT_EQ(tracker_settings(loaded.value().config.tracker).min_face_px, 60);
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
        // 2^32 + 640: cast to int it would be a plausible 640.
        BadCase{valid_toml("width = 4294967936"), "output.width: out of range"},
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
        BadCase{valid_toml() + "[avatar.map.yaw]\ngain = 0\n",
                "avatar.map.yaw.gain: must be in (0, 10]"},
        BadCase{valid_toml() + "[avatar.map.smile]\ngain = \"two\"\n",
                "avatar.map.smile.gain: expected a number"},
        BadCase{valid_toml() + "[avatar.map]\nmouth_open = { curve = 9 }\n",
                "avatar.map.mouth_open.curve: must be in [0.2, 5]"},
        BadCase{valid_toml() + "[avatar.map]\nbrow = { curve = nan }\n",
                "avatar.map.brow.curve: must be in [0.2, 5]"},
        BadCase{valid_toml() + "[avatar.map.pitch]\ndead_zone_deg = -1\n",
                "avatar.map.pitch.dead_zone_deg: must be 0..30 degrees"},
        BadCase{valid_toml() + "[avatar.map.roll]\nmin_deg = 10\nmax_deg = 5\n",
                "avatar.map.roll.min_deg: must be less than max_deg"},
        BadCase{valid_toml() + "[avatar.map.eye_open]\nmax = 2\n",
                "avatar.map.eye_open.max: must be -1..1"},
        BadCase{valid_toml() + "[avatar.map.yaw]\ndead_zone = 1\n",
                "avatar.map.yaw.dead_zone: unknown key"},
        BadCase{valid_toml() + "[avatar.map.jaw]\ngain = 1\n", "avatar.map.jaw: unknown key"},
        BadCase{valid_toml() + "[avatar]\nmap = 3\n", "avatar.map: expected a table"},
        BadCase{valid_toml() + "[avatar.map]\nyaw = 1\n", "avatar.map.yaw: expected a table"},
        BadCase{valid_toml() + "[avatar]\nexpression_beta = -1\n",
                "avatar.expression_beta: must be 0..1000"},
        BadCase{valid_toml() + "[avatar]\nexpression_min_cutoff_hz = 200\n",
                "avatar.expression_min_cutoff_hz: must be 0..100"},
        BadCase{valid_toml() + "[avatar]\ncalibrate_s = 11\n", "avatar.calibrate_s"},
        BadCase{valid_toml() + "min_face_px = 10\n", "tracker.min_face_px: must be 20..2000"},
        BadCase{valid_toml() + "min_face_px = \"small\"\n",
                "tracker.min_face_px: expected a number"},
        BadCase{valid_toml() + "[camera]\nx = 1\n", "camera: unknown section"},
        BadCase{valid_toml() + "[avatar]\nrig = \"portrait\"\n[avatar.portrait]\nframes = 0\n",
                "avatar.portrait.frames: must be 1..50"},
        BadCase{valid_toml() + "[avatar]\nrig = \"portrait\"\n[avatar.portrait]\ncollect_s = 0\n",
                "avatar.portrait.collect_s: must be 0.5..60 seconds"},
        BadCase{valid_toml() +
                    "[avatar.portrait]\nskin_colour = \"#12345\"\n[avatar]\nrig = \"portrait\"\n",
                "avatar.portrait.skin_colour: expected \"#rrggbb\""},
        BadCase{valid_toml() + "[avatar]\nrig = \"portrait\"\n[avatar.portrait]\nhair = \"\"\n",
                "avatar.portrait.hair: must not be empty"},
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
