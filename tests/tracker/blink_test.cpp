// Blinks in the real webcam clips, found by the expression estimator. The
// blink frames and the scoring: tracker/blink_evaluation.hpp.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/blink_evaluation.hpp"
#include "tracker/expression_estimator.hpp"

namespace toonface::tracker {
namespace {

const BlinkTruth& truth_of(const std::string& clip) {
  for (const BlinkTruth& t : webcam_blink_truth())
    if (t.clip == clip) return t;
  ADD_FAILURE() << "no blink truth for " << clip;
  return webcam_blink_truth().front();
}

BlinkScore run_clip(const std::string& path, const BlinkTruth& truth) {
  auto tracker = testing::make_tracker();
  auto estimator = ExpressionEstimator::load(
      {(testing::source_dir() / "models" / "smile_svm.json").string(), ""});
  EXPECT_TRUE(estimator.ok()) << (estimator.ok() ? "" : estimator.error().message);
  if (!tracker || !estimator.ok()) return {};
  cv::VideoCapture capture(path);
  EXPECT_TRUE(capture.isOpened()) << path;
  std::vector<cv::Mat> gray;
  std::vector<std::int64_t> time_us;
  cv::Mat frame;
  for (std::int64_t n = 0; capture.read(frame); ++n) {
    gray.emplace_back();
    cv::cvtColor(frame, gray.back(), cv::COLOR_BGR2GRAY);
    time_us.push_back(n * 66'667);
  }
  const BlinkScore s = score_blinks(detect_blinks(*tracker, *estimator, gray, time_us), truth);
  for (const FrameRange& b : s.missed) std::printf("  missed blink %d-%d\n", b.first, b.last);
  for (const FrameRange& r : s.false_alarm_runs)
    std::printf("  false alarm %d-%d\n", r.first, r.last);
  std::printf("%s: %d frames, %d of %d blinks found, %d false alarms\n", path.c_str(), s.frames,
              s.found, s.listed, s.false_alarms);
  return s;
}

TEST(Blink, ScoresDetectionsAgainstTheListedFrames) {
  const BlinkTruth truth{"clip", 20, {{3, 4}, {10, 10}}, {{15, 16}}};
  std::vector<bool> closed(20, false);
  closed[5] = true;   // one frame after the first blink: found
  closed[15] = true;  // an ignored range: no false alarm
  closed[18] = true;  // nothing listed near: a false alarm
  const BlinkScore s = score_blinks(closed, truth);
  EXPECT_EQ(s.found, 1);
  ASSERT_EQ(s.missed.size(), 1u);
  EXPECT_EQ(s.missed[0].first, 10);
  EXPECT_EQ(s.false_alarms, 1);
}

TEST(Blink, FindsTheBlinksOfVideo14) {
  const BlinkTruth& truth = truth_of("video/webcam/video14.wmv");
  TOONFACE_REQUIRE_DATA(video, truth.clip);
  const BlinkScore r = run_clip(video, truth);
  ASSERT_EQ(r.frames, truth.frames);
  EXPECT_EQ(r.found, 2);
  EXPECT_LE(r.false_alarms, 2);
}

TEST(Blink, FindsTheBlinksOfDefault) {
  const BlinkTruth& truth = truth_of("video/webcam/default.wmv");
  TOONFACE_REQUIRE_DATA(video, truth.clip);
  const BlinkScore r = run_clip(video, truth);
  ASSERT_EQ(r.frames, truth.frames);
  EXPECT_GE(r.found, 5);
  EXPECT_LE(r.false_alarms, 2);
}

}  // namespace
}  // namespace toonface::tracker
