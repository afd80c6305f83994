// Golden images of both shipped rigs at a grid of poses and expressions.
//
// Regenerate (after an intended change, then look at the PNGs):
//   TOONFACE_UPDATE_GOLDEN=1 build/tests/test_avatar --gtest_filter='*Golden*'
// which rewrites tests/avatar/golden/*.png (the portraits' rigs first, after
// an organ library change: bash tests/avatar/golden/portraits.sh).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "avatar/scene.hpp"
#include "tests/avatar/avatar_support.hpp"

namespace toonface::avatar {
namespace {

using namespace toonface::avatar::testing;

constexpr int kWidth = 192;
constexpr int kHeight = 144;
// A pixel "differs" past this (0..255, any channel); an image fails when
// more than kMaxDiffering pixels differ. llvmpipe is deterministic on one
// machine; the slack absorbs rounding changes across Mesa builds, and a
// one-pixel shift of any part changes far more pixels than this (checked
// below).
constexpr int kChannelTolerance = 12;
constexpr int kMaxDiffering = 6;

struct GoldenPose {
  const char* name;
  RigParams params;
};

std::vector<GoldenPose> golden_poses() {
  std::vector<GoldenPose> poses;
  auto add = [&](const char* name, auto set) {
    RigParams p;
    set(p);
    poses.push_back({name, p});
  };
  add("neutral", [](RigParams&) {});
  add("yaw_m30", [](RigParams& p) { p.yaw_deg = -30; });
  add("yaw_p30_pitch_p15", [](RigParams& p) {
    p.yaw_deg = 30;
    p.pitch_deg = 15;
  });
  add("pitch_m20", [](RigParams& p) { p.pitch_deg = -20; });
  add("blink_smile", [](RigParams& p) {
    p.eye_open_left = p.eye_open_right = 0;
    p.smile = 1;
  });
  add("open_brows_gaze", [](RigParams& p) {
    p.mouth_open = 1;
    p.brow_left = p.brow_right = 1;
    p.gaze_x = 1;
  });
  add("wink_roll_wide", [](RigParams& p) {
    p.eye_open_left = 0;
    p.roll_deg = 15;
    p.mouth_wide = 1;
    p.mouth_open = 0.4;
    p.breath = 1;
  });
  return poses;
}

std::string golden_path(const std::string& rig, const std::string& pose) {
  return std::string(TOONFACE_SOURCE_DIR) + "/tests/avatar/golden/" + rig + "_" + pose + ".png";
}

int differing_pixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat worst = channels[0];
  for (const auto& c : channels) worst = cv::max(worst, c);
  return cv::countNonZero(worst > kChannelTolerance);
}

// Renders `rig` at every golden pose and compares with (or, with
// TOONFACE_UPDATE_GOLDEN set, rewrites) tests/avatar/golden/NAME_POSE.png.
void check_goldens(const std::string& name, Rig rig) {
  const bool update = std::getenv("TOONFACE_UPDATE_GOLDEN") != nullptr;
  auto renderer = make_renderer(std::move(rig), kWidth, kHeight);
  ASSERT_TRUE(renderer);
  for (const GoldenPose& pose : golden_poses()) {
    const cv::Mat img = render_mat(*renderer, pose.params);
    const std::string path = golden_path(name, pose.name);
    if (update) {
      write_png(path, img);
      // Not a pass: a run with the variable left set would check nothing.
      ADD_FAILURE() << "wrote " << path << " (TOONFACE_UPDATE_GOLDEN is set; unset it to check)";
      continue;
    }
    const cv::Mat golden = read_png(path);
    ASSERT_FALSE(golden.empty()) << path << " is missing (see the command at the top of "
                                 << __FILE__ << ")";
    ASSERT_EQ(golden.size(), img.size()) << path;
    const int differing = differing_pixels(img, golden);
    EXPECT_LE(differing, kMaxDiffering) << path << ": " << differing << " pixels differ";
    if (differing > kMaxDiffering) write_png("/tmp/" + name + "_" + pose.name + ".png", img);
  }
}

class Golden : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Shipped, Golden, ::testing::Values("kid", "cat"));

TEST_P(Golden, MatchesTheStoredImages) {
  check_goldens(GetParam(), shipped_rig(GetParam()));
}

// Portraits of three different faces (issue 16, measure 4): composed from
// the organ library with every organ and colour set by hand, so they do
// not depend on the photo they were made from (tests/avatar/golden/
// portraits.sh makes them), blink, smile, talk and turn as the kid does.
class PortraitGolden : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Composed, PortraitGolden,
                         ::testing::Values("portrait_bob", "portrait_beard", "portrait_glasses"));

TEST_P(PortraitGolden, MatchesTheStoredImages) {
  auto rig =
      load_rig(std::string(TOONFACE_SOURCE_DIR) + "/tests/avatar/golden/" + GetParam() + ".json");
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  check_goldens(GetParam(), std::move(rig).value());
}

// The tolerance is tight enough: moving one part by one pixel fails (in a
// pose where the part is visible: a closed mouth is a line).
TEST_P(Golden, AOnePixelShiftOfAPartFails) {
  const FrameLayout layout = layout_for(kWidth, kHeight);
  const double one_px = 1.0 / layout.px_per_unit;
  const auto poses = golden_poses();
  struct Case {
    const char* part;
    std::size_t pose;
  };
  for (const Case c : {Case{"eye_white_left", 0}, Case{"pupil_left", 0}, Case{"nose", 0},
                       Case{"brow_right", 0}, Case{"mouth", 5}}) {
    const cv::Mat golden = read_png(golden_path(GetParam(), poses[c.pose].name));
    ASSERT_FALSE(golden.empty());
    for (Vec2 d : {Vec2{one_px, 0}, Vec2{0, one_px}}) {
      Rig rig = shipped_rig(GetParam());
      const int i = rig.part_index(c.part);
      ASSERT_GE(i, 0) << c.part;
      for (Vec2& p : rig.parts[i].base) p = p + d;
      auto renderer = make_renderer(std::move(rig), kWidth, kHeight);
      ASSERT_TRUE(renderer);
      const int differing = differing_pixels(render_mat(*renderer, poses[c.pose].params), golden);
      EXPECT_GT(differing, kMaxDiffering) << c.part << " moved by (" << d.x / one_px << ", "
                                          << d.y / one_px << ") px in " << poses[c.pose].name;
    }
  }
}

}  // namespace
}  // namespace toonface::avatar
