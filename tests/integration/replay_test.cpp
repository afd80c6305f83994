// The whole program on real video: replay to a file and to RTP, received by
// real ffprobe/ffmpeg.
#include <gtest/gtest.h>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

TEST(Replay, Video14ToMp4Is640x480At30FpsForTheSourceDuration) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto out = dir / "avatar.mp4";
  const auto r = run(toonface_exe() + " replay " + shell_quote(clip) + " --output " + out,
                     dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value()) << "ffprobe could not read " << out;
  EXPECT_EQ(p->codec, "h264");
  EXPECT_EQ(p->width, 640);
  EXPECT_EQ(p->height, 480);
  EXPECT_NEAR(p->fps, 30.0, 1e-6);
  EXPECT_NEAR(p->duration_s, 11.4, 0.2);
  EXPECT_NEAR(static_cast<double>(p->frames), 342, 6);
}

TEST(Replay, SizeAndRateOptionsAreHonouredInMkv) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto out = dir / "avatar.mkv";
  const auto r = run(toonface_exe() + " replay " + shell_quote(clip) + " --output " + out +
                         " --size 320x240 --fps 25",
                     dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->width, 320);
  EXPECT_EQ(p->height, 240);
  EXPECT_NEAR(p->fps, 25.0, 1e-6);
  // 88 frames at 15 fps.
  EXPECT_NEAR(p->duration_s, 88.0 / 15, 0.2);
}

TEST(TrackVideo, Video14IsTrackedAndItsYawFollowsTheClmReference) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TOONFACE_REQUIRE_DATA(reference, "video/webcam/clm_reference/video14_pose.txt");
  TOONFACE_REQUIRE_DATA(reference_points, "video/webcam/clm_reference/video14_fp.txt");
  TempDir dir;
  const auto r = run(toonface_exe() + " track-video " + shell_quote(clip), dir.path(), "track");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 171u);
  std::vector<double> ours(lines.size(), 0.0);
  std::vector<bool> tracked(lines.size(), false);
  int tracked_count = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto j = nlohmann::json::parse(lines[i]);
    ASSERT_EQ(j.at("frame").get<std::size_t>(), i);
    ASSERT_TRUE(j.contains("t_ms"));
    if (!j.at("tracked").get<bool>()) continue;
    ASSERT_EQ(j.at("landmarks_px").size(), 68u);
    ASSERT_EQ(j.at("box_px").size(), 4u);
    for (const char* key : {"smile", "eye_open_left", "eye_open_right", "mouth_open"})
      ASSERT_TRUE(j.at("expression").contains(key)) << key;
    tracked[i] = true;
    ours[i] = j.at("pose_deg").at("yaw").get<double>();
    ++tracked_count;
  }
  EXPECT_GE(tracked_count, static_cast<int>(std::ceil(0.95 * 171))) << tracked_count << " of 171";

  // The reference is another tracker, not ground truth: during the fast
  // turn of frames 68-80 its own success flag (video14_fp.txt, column 2) is
  // 0, and our fit there is as unreliable. Compare where the reference
  // trusts itself, one frame clear of its failures (its flag is set from
  // the previous frame's fit, so it lags a frame at each edge).
  std::vector<bool> reference_ok(ours.size(), true);
  {
    std::istringstream points(read_file(reference_points));
    for (std::string line; std::getline(points, line);) {
      std::istringstream fields(line);
      double frame, success;
      if (!(fields >> frame >> success) || success != 0) continue;
      const auto i = static_cast<std::size_t>(frame) - 1;
      for (std::size_t k = i == 0 ? 0 : i - 1; k <= i + 1 && k < ours.size(); ++k)
        reference_ok[k] = false;
    }
  }
  // CLM reference: frame t Tx Ty Tz Rx Ry Rz, Ry = yaw in radians, with the
  // same sign as ours (positive toward the image's left).
  std::vector<double> a, b;
  std::istringstream in(read_file(reference));
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    double frame, t, one, tx, ty, tz, rx, ry, rz;
    if (!(fields >> frame >> t >> one >> tx >> ty >> tz >> rx >> ry >> rz)) continue;
    const auto i = static_cast<std::size_t>(frame) - 1;
    if (i < ours.size() && tracked[i] && reference_ok[i]) {
      a.push_back(ours[i]);
      b.push_back(ry * 180.0 / M_PI);
    }
  }
  ASSERT_GT(a.size(), 150u);
  EXPECT_GE(pearson(a, b), 0.8);
}

}  // namespace
}  // namespace toonface::testing
