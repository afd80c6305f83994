// `toonface run` as systemd runs it: signals, reload, finalized output.
#include <gtest/gtest.h>

#include "tests/integration/helpers.hpp"
#include "tests/realtime/daemon_support.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

TEST(Daemon, SigtermFinalizesTheFileAndSighupReloadsOrRefuses) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "avatar.mkv";
  std::ofstream(config) << config_text(clip, out, "[log]\nlevel = \"info\"\n");
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();

  // A broken config on reload is refused; the daemon keeps running.
  std::ofstream(config) << "[output]\nfps = -1\n";
  daemon.signal(SIGHUP);
  EXPECT_TRUE(logged(daemon, "reload refused")) << daemon.err_so_far();
  // A good one with a new avatar setting is applied live.
  std::ofstream(config) << config_text(clip, out, "[avatar]\nlost_ease_s = 1.0\n");
  daemon.signal(SIGHUP);
  EXPECT_TRUE(logged(daemon, "applied live")) << daemon.err_so_far();
  // Past the 88-frame clip's end (5.9 s), so the loop reopened it once.
  std::this_thread::sleep_for(std::chrono::milliseconds(6500));
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("reload refused"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("output.fps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("applied live"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stopped"), std::string::npos) << r.err;

  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value()) << "the file did not play after SIGTERM";
  EXPECT_EQ(p->width, 640);
  // About 7.2 s of 30 fps ticks, whatever the 15 fps input; every frame the
  // loop rendered reached the file (a slow machine renders fewer, and says so).
  const auto counts = render_counts(r.err);
  ASSERT_TRUE(counts.has_value()) << r.err;
  EXPECT_GT(counts->ticks(), 30 * 6) << r.err;
  EXPECT_LT(counts->ticks(), 30 * 9) << r.err;
  EXPECT_EQ(p->frames, counts->rendered) << r.err;
}

// A tracker setting cannot change under a running tracker: the reload
// rebuilds the pipeline (it used to say "applied live" and drop it).
TEST(Daemon, ReloadingATrackerSettingRestartsThePipeline) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "avatar.mkv";
  std::ofstream(config) << config_text(clip, out, "");
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
  std::ofstream(config) << config_text(clip, out, "[tracker]\nmin_confidence = 0.5\n");
  daemon.signal(SIGHUP);
  EXPECT_TRUE(started(daemon, 2)) << daemon.err_so_far();
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("restarting the pipeline"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("applied live"), std::string::npos) << r.err;
}

// SIGUSR1 asks for a new calibration of the user's rest while running (its
// default action would end the process): the pipeline goes on, unrestarted.
TEST(Daemon, Sigusr1RecalibratesWithoutRestartingThePipeline) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "avatar.mkv";
  std::ofstream(config) << config_text(clip, out, "");
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
  daemon.signal(SIGUSR1);
  EXPECT_TRUE(logged(daemon, "recalibrating")) << daemon.err_so_far();
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.term_signal, 0) << r.err;
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("restarting the pipeline"), std::string::npos) << r.err;
  EXPECT_TRUE(probe(out, dir.path()).has_value()) << r.err;
}

// input.loop = false: the daemon plays a file once and stops by itself,
// with the whole file written.
TEST(Daemon, AFileWithoutLoopIsPlayedOnceAndTheDaemonStops) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "once.mkv";
  std::string text = config_text(clip, out, "");
  text.replace(text.find("loop = true"), 11, "loop = false");
  std::ofstream(config) << text;
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  // The clip is 88 frames at 15 fps, 5.9 s.
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.term_signal, 0) << "still running after 30 s: " << r.err;
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the input ended"), std::string::npos) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value()) << r.err;
  // 5.9 s of 30 fps ticks, every rendered one in the file.
  const auto counts = render_counts(r.err);
  ASSERT_TRUE(counts.has_value()) << r.err;
  EXPECT_GT(counts->ticks(), 30 * 5) << r.err;
  EXPECT_LT(counts->ticks(), 30 * 7) << r.err;
  EXPECT_EQ(p->frames, counts->rendered) << r.err;
}

TEST(Daemon, JournaldGetsSyslogPriorities) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  std::ofstream(config) << config_text(clip, dir / "o.mkv", "");
  Process daemon("env JOURNAL_STREAM=" + journal_stream_for(dir.path(), "daemon") + " " +
                     toonface_exe() + " run --config " + config,
                 dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
  std::this_thread::sleep_for(std::chrono::seconds(1));  // a few frames' worth of log
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_FALSE(lines.empty());
  for (const auto& line : lines)
    EXPECT_TRUE(line.rfind("<6>", 0) == 0 || line.rfind("<4>", 0) == 0 || line.rfind("<3>", 0) == 0)
        << line;
}

}  // namespace
}  // namespace toonface::testing
