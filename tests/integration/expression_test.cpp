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

// The avatar's smile at every output tick of `clip`, replayed with the
// default settings (30 fps out).
std::vector<double> smile_by_tick(const std::string& clip, const TempDir& dir) {
  const auto log = dir / "params.jsonl";
  const auto r = run(toonface_exe() + " replay " + shell_quote(clip) + " --output " +
                         (dir / "out.mkv") + " --params-log " + log,
                     dir.path(), "replay");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::vector<double> smile;
  for (const std::string& line : lines_of(read_file(log)))
    smile.push_back(nlohmann::json::parse(line).at("params").at("smile").get<double>());
  return smile;
}

// video14's wide open grin (frames 157-168, 10.5-11.2 s; the smile model
// scores it 93-100) shows as a grin, at its place and when the clip starts
// with it. The calibration used to take a grin at the start for the user's
// neutral face and subtract it.
TEST(Expression, AGrinShowsWhereverTheClipStarts) {
  TOONFACE_REQUIRE_DATA(clip, "video/webcam/video14.wmv");
  TempDir dir;
  const std::vector<double> plain = smile_by_tick(clip, dir);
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
  const std::vector<double> first = smile_by_tick(grin_first, dir);
  ASSERT_GE(first.size(), 340u);
  // The grin is frames 2-13 of the made clip (ticks 4-27). The avatar eases
  // in over found_ease_s (0.3 s) once the face is found on frame 1.
  for (std::size_t tick = 12; tick <= 26; ++tick) EXPECT_GE(first[tick], 0.6) << "tick " << tick;
  // After it, a stretch where he does not smile (video14's 0.8-1.6 s).
  EXPECT_LT(*std::min_element(first.begin() + 40, first.begin() + 60), 0.1)
      << "not stuck at a grin";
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
