// SIGTERM and SIGINT stop every command promptly, with what it wrote closed
// properly (daemon/signals.hpp): exit 128 + the signal.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Polls (up to `timeout`) until `done()`.
template <typename Done>
bool eventually(Done done, std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

TEST(Signals, TrackVideoStopsOnSigintAfterAWholeLine) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/default.wmv");  // 288 frames
  TempDir dir;
  Process p(toonface_exe() + " track-video " + shell_quote(clip), dir.path(), "track");
  ASSERT_TRUE(eventually(
      [&] { return fs::exists(dir / "track.out") && fs::file_size(dir / "track.out") > 0; }));
  const auto signalled = Clock::now();
  p.signal(SIGINT);
  const auto r = p.wait(std::chrono::seconds(30));
  EXPECT_LT(seconds_since(signalled), 3.0);
  EXPECT_EQ(r.term_signal, 0);
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_EQ(error_lines(r.err), std::vector<std::string>{"toonface: stopped by SIGINT"}) << r.err;
  const auto lines = lines_of(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_LT(lines.size(), 288u) << "it ran to the end";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto j = nlohmann::json::parse(lines[i], nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << "line " << i << " is cut: " << lines[i];
    EXPECT_EQ(j["frame"], i);
  }
}

// The video is finalized up to where the replay stopped.
TEST(Signals, ReplayStopsOnSigtermWithAVideoThatPlays) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/default.wmv");  // 19 s
  TempDir dir;
  const auto out = dir / "avatar.mkv";
  Process p(toonface_exe() + " replay --realtime " + shell_quote(clip) + " -o " + out, dir.path(),
            "replay");
  ASSERT_TRUE(eventually([&] { return fs::exists(out) && fs::file_size(out) > 20000; }));
  const auto signalled = Clock::now();
  p.signal(SIGTERM);
  const auto r = p.wait(std::chrono::seconds(30));
  EXPECT_LT(seconds_since(signalled), 3.0);
  EXPECT_EQ(r.exit_code, 143) << r.err;
  const auto probed = probe(out, dir.path());
  ASSERT_TRUE(probed.has_value()) << r.err;
  EXPECT_GT(probed->frames, 0);
  EXPECT_LT(probed->duration_s, 15.0);
}

// Before its config is read: a config that never arrives (a FIFO nobody
// writes) used to hold the replay with the signals blocked. Configs are
// regular files now, so the FIFO is refused before it is opened; should a
// replay ever open it again, it waits there, and then SIGTERM must end it.
// (The test used to wait 20 s for a writer that can no longer open.)
TEST(Signals, ReplayNeverWaitsOnItsConfig) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto fifo = dir / "config.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  Process p(toonface_exe() + " replay " + shell_quote(clip) + " -o " + (dir / "o.mkv") +
                " --config " + fifo,
            dir.path(), "replay");
  // A reader on the FIFO lets a writer open it: the replay is waiting there.
  int writer = -1;
  const bool waiting = eventually(
      [&] {
        writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
        return writer >= 0 || p.err_so_far().find("error") != std::string::npos ||
               p.err_so_far().find("FIFO") != std::string::npos;
      },
      std::chrono::seconds(20));
  EXPECT_TRUE(waiting) << "neither refused nor reading its config after 20 s";
  const auto signalled = Clock::now();
  if (writer >= 0) p.signal(SIGTERM);
  const auto r = p.wait(std::chrono::seconds(15));
  if (writer >= 0) ::close(writer);
  EXPECT_EQ(r.term_signal, 0) << "still waiting after 15 s";
  EXPECT_LT(seconds_since(signalled), 5.0);
  if (writer >= 0) {
    EXPECT_EQ(r.exit_code, 143) << r.err;
  } else {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(fifo + ": the config file is a FIFO"), std::string::npos) << r.err;
  }
  EXPECT_EQ(error_lines(r.err).size(), 1u) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.mkv"));
}

// The encode stage writes into a folder of mkdtemp's, 0700, never through
// a name planted beforehand: a symlink at the old predictable name
// ($TMPDIR/toonface-bench-PID, planted by the shell that then becomes the
// bench) is left alone. A stop removes the folder.
TEST(Signals, BenchWritesInAPrivateFolderAndStopsOnSigtermRemovingIt) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const fs::path tmp = dir.path() / "tmp";
  const fs::path victim = dir.path() / "victim";
  fs::create_directories(tmp);
  fs::create_directories(victim);
  const std::string script = "ln -s " + shell_quote(victim.string()) + " " +
                             shell_quote(tmp.string()) + "/toonface-bench-$$ && exec " +
                             toonface_exe() + " bench --cores 1 " + shell_quote(clip);
  Process p("env TMPDIR=" + shell_quote(tmp.string()) + " sh -c " + shell_quote(script), dir.path(),
            "bench");
  fs::path made;
  ASSERT_TRUE(eventually([&] {
    for (const auto& e : fs::directory_iterator(tmp))
      if (!fs::is_symlink(e.path()) && fs::exists(e.path() / "bench.mp4")) made = e.path();
    return !made.empty();
  })) << p.err_so_far();
  EXPECT_EQ(made.filename().string().rfind("toonface-bench-", 0), 0u) << made;
  EXPECT_EQ(fs::status(made).permissions() & fs::perms::all, fs::perms::owner_all);
  EXPECT_TRUE(fs::is_empty(victim)) << "the bench wrote through the planted symlink";
  const auto signalled = Clock::now();
  p.signal(SIGTERM);
  const auto r = p.wait(std::chrono::seconds(30));
  EXPECT_LT(seconds_since(signalled), 3.0);
  EXPECT_EQ(r.exit_code, 143) << r.err;
  EXPECT_FALSE(fs::exists(made)) << "the bench's folder is left";
  EXPECT_TRUE(fs::is_empty(victim));
  std::vector<fs::path> left;
  for (const auto& e : fs::directory_iterator(tmp)) left.push_back(e.path());
  ASSERT_EQ(left.size(), 1u) << "only the planted symlink may remain in TMPDIR";
  EXPECT_TRUE(fs::is_symlink(left[0])) << left[0];
  EXPECT_EQ(fs::read_symlink(left[0]), victim) << "the planted symlink was touched";
}

// eval has no loop to check a stop in: after the grace the signal thread
// ends it, and removes the per-face CSV it had half written.
TEST(Signals, EvalIsEndedAfterTheGraceWithoutItsHalfWrittenCsv) {
  TOONFACE_REQUIRE_DATA(afw, "landmarks/afw");
  TempDir dir;
  const auto csv = dir / "faces.csv";
  Process p(toonface_exe() + " eval -m 1 --per-face " + csv, dir.path(), "eval");
  ASSERT_TRUE(eventually([&] { return fs::exists(csv); })) << p.err_so_far();
  const auto signalled = Clock::now();
  p.signal(SIGTERM);
  const auto r = p.wait(std::chrono::seconds(30));
  const double took_s = seconds_since(signalled);
  EXPECT_EQ(r.term_signal, 0);
  EXPECT_EQ(r.exit_code, 143) << r.err;
  EXPECT_LT(took_s, 4.0);
  EXPECT_FALSE(fs::exists(csv)) << "the half-written CSV is left";
  EXPECT_NE(r.err.find("toonface: stopped by SIGTERM (its unfinished output removed)"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace toonface::testing
