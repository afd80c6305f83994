// rig = "portrait" end to end (docs/portrait.md, "In the daemon"): a replay
// starts as the generic rig and ends as the person's portrait; `run` keeps
// the portrait in its state folder, starts the next time with it, and makes
// a new one on SIGUSR2; bad portrait settings are one line, exit 2.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/daemon/rendered_frames.hpp"
#include "tests/integration/helpers.hpp"
#include "tests/realtime/daemon_support.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

TEST(PortraitRig, AReplayStartsAsTheKidAndEndsAsThePersonsPortrait) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  std::ofstream(dir / "p.toml") << "[avatar]\nrig = \"portrait\"\n";
  const auto r =
      run(toonface_exe() + " replay " + shell_quote(clip) + " --config " + (dir / "p.toml") +
              " -o " + (dir / "p.mkv") + " --params-log " + (dir / "params.jsonl"),
          dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, "portrait: made from"), 1) << r.err;
  EXPECT_EQ(r.err.find("kept in"), std::string::npos) << "a replay keeps no portrait: " << r.err;
  const std::vector<std::string> lines = lines_of(read_file(dir / "params.jsonl"));
  ASSERT_GT(lines.size(), 60u);
  const auto first = nlohmann::json::parse(lines.front());
  const auto last = nlohmann::json::parse(lines.back());
  const cv::Mat shown_first = frame_of(dir / "p.mkv", 0, dir);
  const cv::Mat shown_last = frame_of(dir / "p.mkv", static_cast<int>(lines.size()) - 1, dir);
  const cv::Mat kid_first = rig_with("kid", first, dir, "kid-first");
  const cv::Mat kid_last = rig_with("kid", last, dir, "kid-last");
  ASSERT_FALSE(shown_first.empty() || shown_last.empty() || kid_first.empty() || kid_last.empty());
  // The kid at first (the file's coding aside), someone else at the end.
  EXPECT_LT(mean_abs_diff(shown_first, kid_first), 3.0);
  EXPECT_GT(mean_abs_diff(shown_last, kid_last), 8.0);
}

// The daemon's config for a portrait test: change_lighting.wmv (5.9 s) into
// a file, the portrait made from the first second's frontal frames.
std::string portrait_config(const std::string& clip, const std::string& out, bool loop,
                            const std::string& extra = "") {
  std::string text = config_text(clip, out,
                                 "[avatar]\nrig = \"portrait\"\n[avatar.portrait]\nframes = 3\n"
                                 "collect_s = 1.0\n" +
                                     extra);
  if (!loop) text.replace(text.find("loop = true"), 11, "loop = false");
  return text;
}

TEST(PortraitRig, RunKeepsItStartsWithTheKeptOneAndMakesANewOneOnSigusr2) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const std::string state = dir / "state";
  const std::string env = "env STATE_DIRECTORY=" + shell_quote(state) + " ";
  std::ofstream(dir / "once.toml") << portrait_config(clip, dir / "once.mkv", false);
  const auto first = run(env + toonface_exe() + " run --config " + (dir / "once.toml"), dir.path(),
                         "first", std::chrono::seconds(60));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(count_of(first.err, "portrait: made from"), 1) << first.err;
  const fs::path kept = fs::path(state) / "portrait.json";
  ASSERT_TRUE(fs::exists(kept)) << first.err;
  struct stat st {};
  ASSERT_EQ(stat(kept.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u) << "a likeness is the user's alone";
  const auto render = run(toonface_exe() + " render --rig " + shell_quote(kept.string()) +
                              " -p yaw=20 -p eye_open=0 --out " + (dir / "kept.png"),
                          dir.path(), "render");
  EXPECT_EQ(render.exit_code, 0) << render.err;
  const std::string kept_text = read_file(kept);

  // The next start shows the kept one and makes none until SIGUSR2.
  std::ofstream(dir / "loop.toml") << portrait_config(clip, dir / "loop.mkv", true);
  Process daemon(env + toonface_exe() + " run --config " + (dir / "loop.toml"), dir.path(),
                 "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
  EXPECT_NE(daemon.err_so_far().find("portrait: the one kept in"), std::string::npos)
      << daemon.err_so_far();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_EQ(daemon.err_so_far().find("portrait: made from"), std::string::npos)
      << "a kept portrait was made again without being asked: " << daemon.err_so_far();
  daemon.signal(SIGUSR2);
  EXPECT_TRUE(logged(daemon, "portrait: rebuilding")) << daemon.err_so_far();
  EXPECT_TRUE(logged(daemon, "portrait: kept in")) << daemon.err_so_far();
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, "portrait: made from"), 1) << r.err;
  EXPECT_NE(r.err.find("stopped"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(kept));
  // The file is the new one, whole (a rig render loads).
  EXPECT_TRUE(nlohmann::json::accept(read_file(kept)));
  EXPECT_FALSE(kept_text.empty());
}

TEST(PortraitRig, AVariantOrColourThatIsNotThereIsOneLineAndExit2) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const struct {
    const char* extra;
    const char* says;
  } cases[] = {
      {"hair = \"mohawk\"\n", "mohawk"},
      {"hair_colour = \"brown\"\n", "avatar.portrait.hair_colour"},
      {"keep = \"yes\"\n", "avatar.portrait.keep"},
      {"nose = 3\n", "avatar.portrait.nose"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir / "bad.toml") << portrait_config(clip, dir / "bad.mkv", false, c.extra);
    const std::vector<std::string> commands = {
        " run --config ", " replay " + shell_quote(clip) + " -o " + (dir / "r.mkv") + " --config "};
    for (const std::string& command : commands) {
      const auto r = run("env STATE_DIRECTORY=" + shell_quote(dir / "state") + " " +
                             toonface_exe() + command + (dir / "bad.toml"),
                         dir.path(), "bad");
      EXPECT_EQ(r.exit_code, 2) << c.extra << command << r.err;
      const auto errors = error_lines(r.err);
      ASSERT_EQ(errors.size(), 1u) << c.extra << r.err;
      EXPECT_NE(errors[0].find(c.says), std::string::npos) << errors[0];
      EXPECT_NE(errors[0].find("bad.toml"), std::string::npos) << errors[0];
      EXPECT_FALSE(fs::exists(dir / "bad.mkv") || fs::exists(dir / "r.mkv")) << c.extra;
    }
  }
}

}  // namespace
}  // namespace toonface::testing
