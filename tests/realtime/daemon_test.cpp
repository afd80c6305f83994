// `toonface run` as systemd runs it: signals, reload, finalized output.
#include <gtest/gtest.h>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

std::string config_text(const std::string& clip, const std::string& out, const std::string& extra) {
  return "[input]\nsource = \"" + clip +
         "\"\nrealtime = true\nloop = true\n[output]\ntargets = [\"" + out + "\"]\n" + extra;
}

TEST(Daemon, SigtermFinalizesTheFileAndSighupReloadsOrRefuses) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  const auto out = dir / "avatar.mkv";
  std::ofstream(config) << config_text(clip, out, "[log]\nlevel = \"info\"\n");
  Process daemon(toonface_exe() + " run --config " + config, dir.path(), "daemon");
  // Wait for "running" in the log.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (daemon.err_so_far().find("running") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(daemon.err_so_far().find("running"), std::string::npos) << daemon.err_so_far();

  // A broken config on reload is refused; the daemon keeps running.
  std::ofstream(config) << "[output]\nfps = -1\n";
  daemon.signal(SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  // A good one with a new avatar setting is applied live.
  std::ofstream(config) << config_text(clip, out, "[avatar]\nlost_ease_s = 1.0\n");
  daemon.signal(SIGHUP);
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
  // About 7.2 s at 30 fps went out, at a constant rate whatever the 15 fps input.
  EXPECT_GT(p->frames, 30 * 6);
  EXPECT_LT(p->frames, 30 * 9);
}

TEST(Daemon, JournaldGetsSyslogPriorities) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto config = dir / "toonface.toml";
  std::ofstream(config) << config_text(clip, dir / "o.mkv", "");
  Process daemon("env JOURNAL_STREAM=8:1234 " + toonface_exe() + " run --config " + config,
                 dir.path(), "daemon");
  std::this_thread::sleep_for(std::chrono::seconds(3));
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
