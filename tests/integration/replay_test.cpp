// The whole program on real video: replay to a file and to RTP, received by
// real ffprobe/ffmpeg.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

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

// Frame `index` of a video, or a PNG, as raw RGB24 bytes (ffmpeg decodes).
std::string rgb_of(const std::string& path, int index, const std::filesystem::path& dir) {
  const auto raw = dir / ("frame-" + std::to_string(index) + ".rgb");
  const std::string select =
      index < 0 ? "" : " -vf " + shell_quote("select=eq(n\\," + std::to_string(index) + ")");
  const auto r = run("ffmpeg -nostdin -loglevel error -y -i " + shell_quote(path) + select +
                         " -frames:v 1 -f rawvideo -pix_fmt rgb24 " + shell_quote(raw.string()),
                     dir, "ffmpeg");
  return r.exit_code == 0 ? read_file(raw) : std::string();
}

double mean_abs_diff(const std::string& a, const std::string& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    sum += std::abs(static_cast<int>(static_cast<unsigned char>(a[i])) -
                    static_cast<int>(static_cast<unsigned char>(b[i])));
  return a.empty() ? 1e9 : sum / static_cast<double>(a.size());
}

TEST(Replay, ParamsLogHasOneLinePerFrameAndDrawsTheFrameAgain) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto out = dir / "avatar.mkv";
  const auto log = dir / "params.jsonl";
  const auto r = run(
      toonface_exe() + " replay " + shell_quote(clip) + " --output " + out + " --params-log " + log,
      dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value());
  const auto lines = lines_of(read_file(log));
  ASSERT_EQ(static_cast<long>(lines.size()), p->frames);

  std::vector<nlohmann::json> params;
  double min_yaw = 1e9, max_yaw = -1e9;
  int tracked = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto j = nlohmann::json::parse(lines[i]);
    ASSERT_EQ(j.at("tick").get<std::size_t>(), i);
    ASSERT_EQ(j.at("params").size(), 13u) << lines[i];
    params.push_back(j.at("params"));
    tracked += j.at("tracked").get<bool>() ? 1 : 0;
    min_yaw = std::min(min_yaw, j["params"].at("yaw").get<double>());
    max_yaw = std::max(max_yaw, j["params"].at("yaw").get<double>());
  }
  EXPECT_GE(tracked, static_cast<int>(0.9 * static_cast<double>(lines.size())));
  EXPECT_GT(max_yaw - min_yaw, 20.0) << "video14's head turns";

  // The most turned frame, drawn again from its logged parameters, is the
  // frame in the video (up to H.264's loss); its mirror yaw is not.
  std::size_t turned = 0;
  for (std::size_t i = 0; i < params.size(); ++i)
    if (std::abs(params[i]["yaw"].get<double>()) > std::abs(params[turned]["yaw"].get<double>()))
      turned = i;
  auto render = [&](const nlohmann::json& values, const std::string& name) {
    std::string command = toonface_exe() + " render --size 640x480 --out " + (dir / name);
    for (const auto& [key, value] : values.items())
      command += " -p " + key + "=" + std::to_string(value.get<double>());
    const auto rendered = run(command, dir.path(), "render");
    EXPECT_EQ(rendered.exit_code, 0) << rendered.err;
    return rgb_of((dir / name), -1, dir.path());
  };
  nlohmann::json mirrored = params[turned];
  mirrored["yaw"] = -mirrored["yaw"].get<double>();
  const std::string frame = rgb_of(out, static_cast<int>(turned), dir.path());
  ASSERT_EQ(frame.size(), 640u * 480u * 3u);
  const double same = mean_abs_diff(frame, render(params[turned], "same.png"));
  const double other = mean_abs_diff(frame, render(mirrored, "mirrored.png"));
  // H.264 at 2000 kbit/s and 4:2:0 chroma cost about 2.3 of 255 here.
  EXPECT_LT(same, 4.0) << "tick " << turned << ", yaw " << params[turned]["yaw"] << ", mirrored "
                       << other;
  EXPECT_GT(other, 3 * same) << "tick " << turned;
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
