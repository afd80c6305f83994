// rig = "premium_kid" end to end (docs/vdfes.md, "The live rig"): a replay
// of a real clip draws the premium rig with the person's parameters, turning
// as they turn; a broken model file is one line naming it and a non-zero exit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/file_read.hpp"
#include "tests/integration/helpers.hpp"
#include "tests/realtime/daemon_support.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

cv::Mat frame_of(const std::string& video, int index, const TempDir& dir) {
  const std::string png = dir / ("frame-" + std::to_string(index) + ".png");
  const auto r = run("ffmpeg -nostdin -loglevel error -y -i " + shell_quote(video) +
                         " -vf 'select=eq(n\\," + std::to_string(index) + ")' -frames:v 1 " + png,
                     dir.path(), "ffmpeg-frame");
  if (r.exit_code != 0) return {};
  return cv::imread(png);
}

// The premium rig drawn by `render` with one line of a --params-log.
cv::Mat premium_with(const nlohmann::json& logged, const TempDir& dir, const std::string& name) {
  std::string cmd = toonface_exe() + " render --rig premium_kid --out " + (dir / (name + ".png"));
  for (const auto& [param, value] : logged["params"].items())
    cmd += " -p " + param + "=" + std::to_string(value.get<double>());
  const auto r = run(cmd, dir.path(), "render-" + name);
  if (r.exit_code != 0) return {};
  return cv::imread(dir / (name + ".png"));
}

TEST(PremiumRig, AReplayOfARealClipDrawsItWithThePersonsTurnsAndFaces) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  std::ofstream(dir / "p.toml") << "[avatar]\nrig = \"premium_kid\"\n";
  const auto r =
      run(toonface_exe() + " replay " + shell_quote(clip) + " --config " + (dir / "p.toml") +
              " -o " + (dir / "p.mkv") + " --params-log " + (dir / "params.jsonl"),
          dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(read_file(dir / "params.jsonl"));
  ASSERT_GT(lines.size(), 100u);
  // The frames where the person looks furthest left and right.
  std::size_t left = 0, right = 0;
  double min_yaw = 1e9, max_yaw = -1e9;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const double yaw = nlohmann::json::parse(lines[i])["params"]["yaw"].get<double>();
    if (yaw < min_yaw) min_yaw = yaw, left = i;
    if (yaw > max_yaw) max_yaw = yaw, right = i;
  }
  EXPECT_GT(max_yaw - min_yaw, 10.0) << "the person turns in video14";
  for (const std::size_t i : {left, right}) {
    const cv::Mat shown = frame_of(dir / "p.mkv", static_cast<int>(i), dir);
    const cv::Mat drawn =
        premium_with(nlohmann::json::parse(lines[i]), dir, "at" + std::to_string(i));
    ASSERT_FALSE(shown.empty() || drawn.empty()) << i;
    // The premium rig with that frame's parameters (the file's coding aside).
    EXPECT_LT(mean_abs_diff(shown, drawn), 3.0) << "frame " << i;
  }
  EXPECT_GT(mean_abs_diff(frame_of(dir / "p.mkv", static_cast<int>(left), dir),
                          frame_of(dir / "p.mkv", static_cast<int>(right), dir)),
            4.0)
      << "turning left and right look different";
}

TEST(PremiumRig, ABrokenModelFileIsOneLineNamingItAndANonZeroExit) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  auto bytes = read_regular_file((source_dir() / "models" / "rigs" / "premium_kid.vdfes").string(),
                                 64 << 20, "model");
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  std::ofstream(dir / "cut.vdfes", std::ios::binary) << bytes->substr(0, bytes->size() / 2);
  std::ofstream(dir / "p.toml") << "[avatar]\nrig = \"" << (dir / "cut.vdfes") << "\"\n";
  const std::vector<std::string> commands = {
      " render --rig " + (dir / "cut.vdfes") + " --out " + (dir / "x.png"),
      " replay " + shell_quote(clip) + " -o " + (dir / "r.mkv") + " --config " + (dir / "p.toml")};
  for (const std::string& command : commands) {
    const auto r = run(toonface_exe() + command, dir.path(), "broken");
    EXPECT_NE(r.exit_code, 0) << command;
    const auto errors = error_lines(r.err);
    ASSERT_EQ(errors.size(), 1u) << command << r.err;
    EXPECT_NE(errors[0].find("cut.vdfes"), std::string::npos) << errors[0];
    EXPECT_NE(errors[0].find("checksum"), std::string::npos) << errors[0];
    EXPECT_FALSE(fs::exists(dir / "x.png") || fs::exists(dir / "r.mkv")) << command;
  }
}

}  // namespace
}  // namespace toonface::testing
