#include "tracker/blink_evaluation.hpp"

#include "common/check.hpp"

namespace toonface::tracker {
namespace {

bool near(const FrameRange& r, int first, int last, int slack) {
  return first <= r.last + slack && last >= r.first - slack;
}

}  // namespace

const std::vector<BlinkTruth>& webcam_blink_truth() {
  static const std::vector<BlinkTruth> truth = {
      // Closed at 9-10 (half at 11) and at 31 (half at 32). Ignored: 146-148
      // and 165-167 (lids half down), 33-41 (looking down, eyes narrow).
      {"video/webcam/video14.wmv", 171, {{9, 11}, {31, 32}}, {{33, 41}, {146, 148}, {165, 167}}},
      // Six full blinks, no partial ones.
      {"video/webcam/default.wmv",
       288,
       {{19, 20}, {78, 80}, {113, 114}, {152, 153}, {250, 251}, {281, 283}},
       {}},
  };
  return truth;
}

BlinkScore score_blinks(const std::vector<bool>& closed, const BlinkTruth& truth) {
  BlinkScore score;
  score.frames = static_cast<int>(closed.size());
  score.listed = static_cast<int>(truth.blinks.size());
  std::vector<FrameRange> runs;
  for (int i = 0; i < score.frames; ++i) {
    if (!closed[static_cast<size_t>(i)]) continue;
    int j = i;
    while (j + 1 < score.frames && closed[static_cast<size_t>(j + 1)]) ++j;
    runs.push_back({i, j});
    i = j;
  }
  for (const FrameRange& b : truth.blinks) {
    bool hit = false;
    for (const FrameRange& r : runs) hit = hit || near(b, r.first, r.last, 1);
    if (hit) {
      ++score.found;
    } else {
      score.missed.push_back(b);
    }
  }
  for (const FrameRange& r : runs) {
    bool explained = false;
    for (const FrameRange& b : truth.blinks) explained = explained || near(b, r.first, r.last, 1);
    for (const FrameRange& b : truth.ignored) explained = explained || near(b, r.first, r.last, 1);
    if (!explained) {
      ++score.false_alarms;
      score.false_alarm_runs.push_back(r);
    }
  }
  return score;
}

std::vector<bool> detect_blinks(FaceTracker& tracker, ExpressionEstimator& estimator,
                                const std::vector<cv::Mat>& gray,
                                const std::vector<std::int64_t>& time_us) {
  TOONFACE_CHECK(gray.size() == time_us.size(), "detect_blinks needs one time per frame");
  std::vector<bool> closed;
  for (size_t n = 0; n < gray.size(); ++n) {
    const FaceState state = tracker.track(gray[n], time_us[n], n);
    bool blink = false;
    if (state.tracked) {
      const Expression e = estimator.estimate(gray[n], state.face.landmarks, state.face.pose);
      blink = e.blink_left || e.blink_right;
    } else {
      estimator.reset_user();
    }
    closed.push_back(blink);
  }
  return closed;
}

}  // namespace toonface::tracker
