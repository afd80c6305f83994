// Blinks in the real webcam clips, found by the expression estimator.
//
// How the blink frames were found: every frame of both clips was extracted
// with ffmpeg, a strip around both eyes was cut from each (positions from
// the CLM reference track) and the strips were tiled and looked at, frame
// by frame, then the candidates enlarged. Frame numbers are 0-based decode
// order (= FaceState::frame_sequence here). A blink is listed when both
// lids visibly close; partial narrowing is listed separately as "ignored"
// (neither required nor a false alarm).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/expression_estimator.hpp"

namespace toonface::tracker {
namespace {

struct Range {
  int first, last;  // inclusive
};

struct BlinkTruth {
  std::vector<Range> blinks;
  std::vector<Range> ignored;
};

// video14: closed at 9-10 (half at 11) and at 31 (half at 32). Ignored:
// 146-148 and 165-167 (lids half down), 33-41 (looking down, eyes narrow).
const BlinkTruth kVideo14{{{9, 11}, {31, 32}}, {{33, 41}, {146, 148}, {165, 167}}};
// default: six full blinks, no partial ones.
const BlinkTruth kDefault{{{19, 20}, {78, 80}, {113, 114}, {152, 153}, {250, 251}, {281, 283}}, {}};

struct BlinkResult {
  int frames = 0;
  int found = 0;         // listed blinks with a detection within +-1 frame
  int false_alarms = 0;  // detection runs touching no listed or ignored range
};

bool near(const Range& r, int first, int last, int slack) {
  return first <= r.last + slack && last >= r.first - slack;
}

BlinkResult run_clip(const std::string& path, const BlinkTruth& truth) {
  BlinkResult result;
  auto tracker = testing::make_tracker();
  auto estimator = ExpressionEstimator::load(
      {(testing::source_dir() / "models" / "smile_svm.json").string(), ""});
  EXPECT_TRUE(estimator.ok()) << (estimator.ok() ? "" : estimator.error().message);
  if (!tracker || !estimator.ok()) return result;
  cv::VideoCapture capture(path);
  EXPECT_TRUE(capture.isOpened()) << path;
  std::vector<bool> blink;
  cv::Mat frame, gray;
  for (std::uint64_t n = 0; capture.read(frame); ++n) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    const FaceState state = tracker->track(gray, static_cast<std::int64_t>(n) * 66'667, n);
    bool closed = false;
    if (state.tracked) {
      const Expression e = estimator->estimate(gray, state.face.landmarks, state.face.pose);
      closed = e.blink_left || e.blink_right;
    } else {
      estimator->reset_user();
    }
    blink.push_back(closed);
  }
  result.frames = static_cast<int>(blink.size());
  std::vector<Range> runs;
  for (int i = 0; i < result.frames; ++i) {
    if (!blink[static_cast<size_t>(i)]) continue;
    int j = i;
    while (j + 1 < result.frames && blink[static_cast<size_t>(j + 1)]) ++j;
    runs.push_back({i, j});
    i = j;
  }
  for (const Range& b : truth.blinks) {
    bool hit = false;
    for (const Range& r : runs) hit = hit || near(b, r.first, r.last, 1);
    result.found += hit;
    if (!hit) std::printf("  missed blink %d-%d\n", b.first, b.last);
  }
  for (const Range& r : runs) {
    bool explained = false;
    for (const Range& b : truth.blinks) explained = explained || near(b, r.first, r.last, 1);
    for (const Range& b : truth.ignored) explained = explained || near(b, r.first, r.last, 1);
    if (!explained) {
      ++result.false_alarms;
      std::printf("  false alarm %d-%d\n", r.first, r.last);
    }
  }
  std::printf("%s: %d frames, %d of %zu blinks found, %d false alarms\n", path.c_str(),
              result.frames, result.found, truth.blinks.size(), result.false_alarms);
  return result;
}

TEST(Blink, FindsTheBlinksOfVideo14) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/video14.wmv");
  const BlinkResult r = run_clip(video, kVideo14);
  ASSERT_EQ(r.frames, 171);
  EXPECT_EQ(r.found, 2);
  EXPECT_LE(r.false_alarms, 2);
}

TEST(Blink, FindsTheBlinksOfDefault) {
  TOONFACE_REQUIRE_DATA(video, "video/webcam/default.wmv");
  const BlinkResult r = run_clip(video, kDefault);
  ASSERT_EQ(r.frames, 288);
  EXPECT_GE(r.found, 5);
  EXPECT_LE(r.false_alarms, 2);
}

}  // namespace
}  // namespace toonface::tracker
