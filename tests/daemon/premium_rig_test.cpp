// rig = "premium_kid" end to end (docs/vdfes.md, "The live rig"): a replay
// of a real clip draws the premium rig with the person's parameters, turning
// as they turn; a broken model file is one line naming it and a non-zero exit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/file_read.hpp"
#include "tests/daemon/rendered_frames.hpp"
#include "tests/integration/helpers.hpp"
#include "tests/realtime/daemon_support.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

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
        rig_with("premium_kid", nlohmann::json::parse(lines[i]), dir, "at" + std::to_string(i));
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
