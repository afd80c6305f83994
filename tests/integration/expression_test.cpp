// Issue 14: expressions survive the calibration, and faces of every size
// are found, through the whole program on clips made at test time with a
// real ffmpeg.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/integration/helpers.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing {
namespace {

// The avatar's parameter `name` at every output tick of `clip`, replayed
// with the default settings (30 fps out).
std::vector<double> param_by_tick(const std::string& clip, const TempDir& dir,
                                  const std::string& name) {
  const auto log = dir / "params.jsonl";
  const auto r = run(toonface_exe() + " replay " + shell_quote(clip) + " --output " +
                         (dir / "out.mkv") + " --params-log " + log,
                     dir.path(), "replay");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<double> values;
  for (const std::string& line : lines_of(read_file(log)))
    values.push_back(nlohmann::json::parse(line).at("params").at(name).get<double>());
  return values;
}

// video14's wide open grin (frames 157-168, 10.5-11.2 s; the smile model
// scores it 93-100) shows as a grin, at its place and when the clip starts
// with it. The calibration used to take a grin at the start for the user's
// neutral face and subtract it.
TEST(Expression, AGrinShowsWhereverTheClipStarts) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const std::vector<double> plain = param_by_tick(clip, dir, "smile");
  ASSERT_GE(plain.size(), 340u);
  // 11 s at 30 fps.
  EXPECT_GE(plain[330], 0.6) << "the grin at 11 s";
  EXPECT_LT(plain[220], 0.3) << "no grin at 7.3 s";

  const auto grin_first = dir / "grin_first.mkv";
  const auto made = run("ffmpeg -loglevel error -y -i " + shell_quote(clip) +
                            " -an -filter_complex \"[0:v]trim=start_frame=155,setpts=PTS-STARTPTS"
                            "[a];[0:v]trim=end_frame=155,setpts=PTS-STARTPTS[b];[a][b]concat="
                            "n=2:v=1[out]\" -map \"[out]\" -c:v ffv1 " +
                            grin_first,
                        dir.path(), "ffmpeg");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::vector<double> first = param_by_tick(grin_first, dir, "smile");
  ASSERT_GE(first.size(), 340u);
  // The grin is frames 2-13 of the made clip (ticks 4-27). The avatar eases
  // in over found_ease_s (0.3 s) once the face is found on frame 1.
  for (std::size_t tick = 12; tick <= 26; ++tick) EXPECT_GE(first[tick], 0.6) << "tick " << tick;
  // After it, a stretch where he does not smile (video14's 0.8-1.6 s).
  EXPECT_LT(*std::min_element(first.begin() + 40, first.begin() + 60), 0.1)
      << "not stuck at a grin";
}

// video14's strong brow raise at 9 s (frames 134-138, eyes wide, brows
// high): dlib's fit puts the brows lower there, so the brows are read from
// the image. The avatar's brows rise at least half way; a second before,
// with the face at rest, they stay down.
TEST(Expression, TheBrowRaiseAtNineSecondsShows) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const std::vector<double> left = param_by_tick(clip, dir, "brow_left");
  const std::vector<double> right = param_by_tick(clip, dir, "brow_right");
  ASSERT_GE(left.size(), 340u);
  ASSERT_EQ(left.size(), right.size());
  // Frames 134-138 are ticks 268-277; the filter takes a tick or two.
  const double raised = *std::max_element(left.begin() + 268, left.begin() + 280);
  EXPECT_GE(raised, 0.5);
  EXPECT_GE(*std::max_element(right.begin() + 268, right.begin() + 280), 0.5);
  // Frames 126-131 (ticks 252-263): the face at rest.
  EXPECT_LT(*std::max_element(left.begin() + 252, left.begin() + 263), 0.3);
}

// A 1920x1080 clip with video14 at a quarter of its size in the middle
// (41 px faces), made by ffmpeg: the default settings track it.
TEST(Expression, AFortyPixelFaceInA1080pClipIsTrackedAtTheDefaults) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const auto small = dir / "small_face_1080p.mp4";
  const auto made = run("ffmpeg -loglevel error -y -i " + shell_quote(clip) +
                            " -an -vf scale=160:120,pad=1920:1080:880:480:black -c:v libx264 "
                            "-preset ultrafast -crf 12 " +
                            small,
                        dir.path(), "ffmpeg");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto r = run(toonface_exe() + " track-video " + small, dir.path(), "track-video");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int frames = 0, tracked = 0;
  for (const std::string& line : lines_of(r.out)) {
    const auto j = nlohmann::json::parse(line);
    ++frames;
    if (!j.at("tracked").get<bool>()) continue;
    ++tracked;
    const auto& box = j.at("box_px");
    EXPECT_GE(box[0].get<double>(), 840) << line.substr(0, 80);
    EXPECT_LE(box[0].get<double>() + box[2].get<double>(), 1080) << line.substr(0, 80);
  }
  EXPECT_EQ(frames, 171);
  EXPECT_GE(tracked, 163) << ">= 95% of the frames";
}

}  // namespace
}  // namespace toonface::testing
