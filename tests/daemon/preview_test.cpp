// `--preview`: without a display the run goes on without the window, after
// one line saying why; under a real X server (Xvfb) the window exists, shows
// frames, and the output is the same.
#include "daemon/preview.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <regex>

#include "daemon/config.hpp"
#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::daemon {
namespace {

using toonface::testing::lines_of;
using toonface::testing::probe;
using toonface::testing::run;
using toonface::testing::shell_quote;
using toonface::testing::TempDir;

// 88 frames at 15 fps, shown at 30 fps: tick k covers k/30 s up to the end
// of the last frame (88/15 s).
constexpr long kChangeLightingFramesAt30 = 176;

std::string exe() {
  return shell_quote(TOONFACE_EXE);
}

bool on_path(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(Preview, WithoutADisplayOpenFailsSayingWhy) {
  ::unsetenv("DISPLAY");
  ::unsetenv("WAYLAND_DISPLAY");
  EXPECT_EQ(preview_unavailable_reason(), "no display ($DISPLAY and $WAYLAND_DISPLAY are not set)");
  auto preview = Preview::open(PreviewOptions{});
  ASSERT_FALSE(preview.ok());
  EXPECT_EQ(preview.error().message, preview_unavailable_reason());
  ::setenv("DISPLAY", ":77", 1);  // set, so the reason is gone (the server is not)
  EXPECT_EQ(preview_unavailable_reason(), "");
}

TEST(Preview, AnUnreachableDisplayIsAnErrorNotACrash) {
  ::setenv("DISPLAY", ":7357", 1);  // no X server there
  ::unsetenv("WAYLAND_DISPLAY");
  auto preview = Preview::open(PreviewOptions{});
  ASSERT_FALSE(preview.ok());
  EXPECT_FALSE(preview.error().message.empty());
  EXPECT_EQ(preview.error().message.find('\n'), std::string::npos) << preview.error().message;
}

TEST(Preview, ReplayWithoutADisplayWarnsOnceAndWritesEveryFrame) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto out = dir / "avatar.mp4";
  const auto r = run("env -u DISPLAY -u WAYLAND_DISPLAY " + exe() + " replay " + shell_quote(clip) +
                         " --output " + shell_quote(out) + " --preview",
                     dir.path(), "replay");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int warnings = 0;
  for (const auto& line : lines_of(r.err)) {
    if (line.rfind("toonface: --preview: ", 0) != 0) continue;
    ++warnings;
    EXPECT_EQ(line,
              "toonface: --preview: no display ($DISPLAY and $WAYLAND_DISPLAY are not set); "
              "running without the window");
  }
  EXPECT_EQ(warnings, 1) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->frames, kChangeLightingFramesAt30);
}

TEST(Preview, UnderXvfbTheWindowShowsFramesAndTheOutputIsComplete) {
  if (!on_path("xvfb-run") || !on_path("xwininfo"))
    GTEST_FAIL() << "xvfb-run and xwininfo are needed (scripts/install-deps.sh installs them)";
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/change_lighting.wmv");
  TempDir dir;
  const auto out = dir / "avatar.mp4";
  const auto tree = dir / "tree.txt";
  const auto shot = dir / "shot.rgb";
  // Paced like a camera (about 6 s of frames once the models are loaded), so
  // the window is up while xwininfo looks and ffmpeg grabs the screen (no
  // window manager: it sits at 0,0). Waits for the window rather than a fixed
  // time: loading takes longer on a loaded machine.
  const std::string inner =
      exe() + " replay " + shell_quote(clip) + " --output " + shell_quote(out) +
      " --preview --realtime & pid=$!; "
      "for i in $(seq 150); do xwininfo -root -tree | grep -q '\"toonface preview\"' && break; "
      "sleep 0.1; done; sleep 0.5; xwininfo -root -tree > " +
      shell_quote(tree) +
      "; ffmpeg -v error -f x11grab -video_size 640x480 -i \"$DISPLAY\" "
      "-frames:v 1 -f rawvideo -pix_fmt rgb24 " +
      shell_quote(shot) + "; wait $pid";
  const auto r =
      run("xvfb-run -a -s '-screen 0 1024x768x24' sh -c " + shell_quote(inner), dir.path(), "xvfb");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("--preview:"), std::string::npos) << r.err;
  const std::string windows = toonface::testing::read_file(tree);
  EXPECT_NE(windows.find("\"toonface preview\""), std::string::npos) << windows;
  // The window shows the avatar: the config's background in the corner, the
  // character's face (not the background) in the middle.
  const std::string pixels = toonface::testing::read_file(shot);
  ASSERT_EQ(pixels.size(), 640u * 480 * 3);
  auto pixel = [&](int x, int y, int c) {
    return static_cast<int>(static_cast<unsigned char>(pixels[(y * 640 + x) * 3 + c]));
  };
  const auto background = AvatarConfig{}.background_rgba;  // the default replay uses
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(pixel(8, 8, c), background[c], 2) << "channel " << c;
  int differing = 0;
  for (int c = 0; c < 3; ++c) differing += std::abs(pixel(320, 240, c) - background[c]) > 40;
  EXPECT_GT(differing, 0);
  // The window drew frames the loop rendered (it may skip some, never hold
  // the loop), and none twice.
  std::smatch drawn;
  ASSERT_TRUE(std::regex_search(r.err, drawn, std::regex("preview: (\\d+) frames drawn"))) << r.err;
  const auto counts = toonface::testing::render_counts(r.err);
  ASSERT_TRUE(counts.has_value()) << r.err;
  EXPECT_GT(std::stol(drawn[1]), counts->rendered / 4) << r.err;
  EXPECT_LE(std::stol(drawn[1]), counts->rendered) << r.err;
  const auto p = probe(out, dir.path());
  ASSERT_TRUE(p.has_value());
  // Paced by the clock: the clip's length in 30 fps ticks, each either
  // rendered (and in the file) or skipped late on a loaded machine (26 of 176
  // seen here with a qemu guest running).
  EXPECT_NEAR(static_cast<double>(counts->ticks()), kChangeLightingFramesAt30, 2) << r.err;
  EXPECT_EQ(p->frames, counts->rendered) << r.err;
}

}  // namespace
}  // namespace toonface::daemon
