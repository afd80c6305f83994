// `toonface run` through reloads that fail, restarts and a missing camera:
// the daemon lives on, and nothing it recorded is lost.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "tests/integration/helpers.hpp"
#include "tests/realtime/daemon_support.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> videos_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".mkv" || ext == ".mp4" || ext == ".avi") names.push_back(e.path().filename());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Each of these passes the config's validation or not, but none can be
// built: the reload is refused in one line naming the problem, and the
// running pipeline never stops (one "running", one file that covers the
// whole run, no stub of the refused outputs).
TEST(DaemonLife, AReloadWhosePartsCannotBeMadeIsRefusedAndTheRunningPipelineGoesOn) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "avatar.mkv";
  const auto rig = dir / "rig.json";
  std::ofstream(rig) << "this is not JSON\n";
  std::ofstream(config) << config_text(clip, out, "");
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();

  struct BadReload {
    std::string config;
    std::string named;  // what its refusal must name
  };
  const std::vector<BadReload> bad = {
      {config_text(clip, dir / "x.avi", ""), "x.avi"},
      {config_text(dir / "missing.wmv", out, ""), dir / "missing.wmv"},
      {config_text(clip, out, "[avatar]\nrig = \"" + rig + "\"\n"), rig},
      {config_text(clip, dir / "no such folder/avatar.mkv", ""), "no such folder"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    std::ofstream(config) << bad[i].config;
    daemon.signal(SIGHUP);
    ASSERT_TRUE(logged(daemon, "reload refused", static_cast<int>(i) + 1)) << bad[i].named << ":\n"
                                                                           << daemon.err_so_far();
    const auto lines = lines_of(daemon.err_so_far());
    std::string refusal;
    for (const auto& line : lines)
      if (line.find("reload refused") != std::string::npos) refusal = line;
    EXPECT_NE(refusal.find(bad[i].named), std::string::npos) << refusal;
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, "reload refused"), 4) << r.err;
  EXPECT_EQ(starts_in(r.err), 1) << "the pipeline was restarted:\n" << r.err;
  EXPECT_EQ(videos_in(dir.path()), std::vector<std::string>{"avatar.mkv"}) << "a stub was left";
  EXPECT_FALSE(fs::exists(dir / "no such folder"));

  // Frames kept flowing to the file: every tick of the one run is in it.
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value()) << r.err;
  const auto counts = render_counts(r.err);
  ASSERT_TRUE(counts.has_value()) << r.err;
  EXPECT_EQ(p->frames, counts->rendered) << r.err;
  EXPECT_NEAR(p->duration_s, counts->ticks() / 30.0, 0.2) << r.err;
}

// Reloads that restart the pipeline: one that changes only the tracker
// keeps the file (it grows on); one that changes the file's encoding
// finishes it, and the next run writes avatar-2.mkv, then avatar-3.mkv.
// Together they hold the whole run.
TEST(DaemonLife, RestartsKeepEveryRecordedSecondInTheFileOrItsNumberedSuccessors) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "avatar.mkv";
  auto with = [&](const std::string& tracker, int bitrate_kbps) {
    std::string text = config_text(clip, out, "[tracker]\nmin_confidence = " + tracker + "\n");
    return text.replace(text.find("[output]\n"), 9,
                        "[output]\nbitrate_kbps = " + std::to_string(bitrate_kbps) + "\n");
  };
  std::ofstream(config) << with("0.30", 2000);
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
  const std::vector<std::string> reloads = {with("0.31", 2000), with("0.32", 2000),
                                            with("0.32", 1500), with("0.33", 1500),
                                            with("0.33", 2000), with("0.34", 2000)};
  for (std::size_t i = 0; i < reloads.size(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    std::ofstream(config) << reloads[i];
    daemon.signal(SIGHUP);
    ASSERT_TRUE(started(daemon, static_cast<int>(i) + 2)) << daemon.err_so_far();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, "reload refused"), 0) << r.err;

  const std::vector<std::string> expected = {"avatar-2.mkv", "avatar-3.mkv", "avatar.mkv"};
  ASSERT_EQ(videos_in(dir.path()), expected) << r.err;
  double recorded_s = 0;
  for (const auto& name : expected) {
    const auto p = probe(dir / name, dir.path());
    ASSERT_TRUE(p.has_value()) << name << " does not play";
    EXPECT_GT(p->duration_s, 1.0) << name;
    recorded_s += p->duration_s;
  }
  const auto first = log_time_s(r.err, "info: running");
  const auto last = log_time_s(r.err, "info: stopped");
  ASSERT_TRUE(first && last) << r.err;
  // From the first tick to the last: only the few ticks of each switch to a
  // new file are in none of them.
  EXPECT_NEAR(recorded_s, *last - *first, 0.6) << r.err;
}

// The shipped config with no camera plugged in: the daemon runs, says once
// that it waits for the camera, and sends the idle avatar meanwhile, also
// across a restart. (A camera that then appears: tests/v4l2, group
// hotplug.)
TEST(DaemonLife, AMissingCameraIsWaitedForWithTheIdleAvatarOnTheOutputsAndSaidOnce) {
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "idle.mkv";
  const auto camera = dir / "video0";
  auto text = [&](const std::string& min_confidence) {
    return "[input]\nsource = \"v4l2:" + camera +
           "\"\nreopen_interval_ms = 100\n[output]\ntargets = [\"" + out +
           "\"]\n[tracker]\nmin_confidence = " + min_confidence + "\n";
  };
  std::ofstream(config) << text("0.3");
  const auto track_log = dir / "track.jsonl";
  Process daemon(toonface_exe() + " run --config " + config + " --track-log " + track_log,
                 dir.path(), "daemon");
  ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  std::ofstream(config) << text("0.4");
  daemon.signal(SIGHUP);
  ASSERT_TRUE(started(daemon, 2)) << daemon.err_so_far();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  daemon.signal(SIGTERM);
  const auto r = daemon.wait(std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_of(r.err, "waiting for the camera"), 1) << r.err;
  EXPECT_NE(r.err.find("waiting for the camera: " + camera), std::string::npos) << r.err;
  EXPECT_EQ(count_of(r.err, "input lost"), 0) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value()) << r.err;
  EXPECT_GT(p->duration_s, 2.5) << "the idle avatar did not go on being written\n" << r.err;
  // The track log (landmarks, when there is a face) is its owner's alone.
  struct stat st {};
  ASSERT_EQ(::stat(track_log.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

// An output that cannot open at the start (here a folder not made yet, as a
// virtual camera whose module is not loaded) no longer stops the daemon: it
// is said once, the other output runs from the start, and the missing one is
// tried again until it opens, in a restart that keeps the other one growing
// (one file, no numbered second). With reopen_interval_ms = 0 it is left out
// and never tried again. Nothing is left of it meanwhile.
TEST(DaemonLife, AnOutputThatCannotOpenAtTheStartIsTriedAgainWhileTheOthersRun) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  for (const int retry_ms : {300, 0}) {
    SCOPED_TRACE("reopen_interval_ms = " + std::to_string(retry_ms));
    TempDir dir;
    const auto config = dir / "toonface.toml";
    const auto good = dir / "good.mkv";
    const auto later_dir = dir / "later";
    const std::string later = (fs::path(later_dir) / "later.mp4").string();
    std::ofstream(config) << "[input]\nsource = \"" + clip +
                                 "\"\nrealtime = true\nloop = true\n[output]\ntargets = [\"" +
                                 good + "\", \"" + later +
                                 "\"]\nreopen_interval_ms = " + std::to_string(retry_ms) + "\n";
    Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
    ASSERT_TRUE(started(daemon, 1)) << daemon.err_so_far();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    EXPECT_EQ(starts_in(daemon.err_so_far()), 1) << daemon.err_so_far();
    fs::create_directory(later_dir);
    if (retry_ms > 0) {
      EXPECT_TRUE(logged(daemon, "restarting the pipeline with it")) << daemon.err_so_far();
      EXPECT_TRUE(started(daemon, 2)) << daemon.err_so_far();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    daemon.signal(SIGTERM);
    const auto r = daemon.wait(std::chrono::seconds(30));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string said = retry_ms > 0 ? "running without it, trying again every 300 ms"
                                          : "running without it until the next reload";
    EXPECT_EQ(count_of(r.err, said), 1) << r.err;
    EXPECT_NE(r.err.find("output " + later + ": "), std::string::npos) << r.err;
    EXPECT_EQ(videos_in(dir.path()), std::vector<std::string>{"good.mkv"}) << r.err;
    const auto p = probe(good, dir.path());
    ASSERT_TRUE(p.has_value()) << r.err;
    EXPECT_GT(p->duration_s, 3.5) << "the good output did not run the whole time\n" << r.err;
    if (retry_ms > 0) {
      EXPECT_EQ(videos_in(later_dir), std::vector<std::string>{"later.mp4"}) << r.err;
      const auto q = probe(later, dir.path());
      ASSERT_TRUE(q.has_value()) << r.err;
      EXPECT_GT(q->duration_s, 1.5) << r.err;
      EXPECT_LT(q->duration_s, p->duration_s) << r.err;
    } else {
      EXPECT_TRUE(videos_in(later_dir).empty()) << r.err;
      EXPECT_EQ(starts_in(r.err), 1) << r.err;
    }
  }
}

}  // namespace
}  // namespace toonface::testing
