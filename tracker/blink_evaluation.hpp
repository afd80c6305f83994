// The blink measure on the webcam clips: which frames show a blink (looked
// at by eye), and how a detector's per-frame answers score against them.
// Shared by the tests (tests/tracker/blink_test.cpp) and
// `toonface eval-expression`, so both report the same figures.
//
// How the blink frames were found: every frame of both clips was extracted
// with ffmpeg, a strip around both eyes was cut from each (positions from
// the CLM reference track) and the strips were tiled and looked at, frame
// by frame, then the candidates enlarged. Frame numbers are 0-based decode
// order (= FaceState::frame_sequence). A blink is listed when both lids
// visibly close; partial narrowing is listed separately as "ignored"
// (neither required nor a false alarm).
#pragma once

#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "tracker/expression_estimator.hpp"
#include "tracker/face_tracker.hpp"

namespace toonface::tracker {

struct FrameRange {
  int first = 0;
  int last = 0;  // inclusive
};

struct BlinkTruth {
  std::string clip;  // relative to the shared data folder
  int frames = 0;    // the clip's frame count
  std::vector<FrameRange> blinks;
  std::vector<FrameRange> ignored;
};

// video14 (2 blinks) and default (6 blinks).
const std::vector<BlinkTruth>& webcam_blink_truth();

struct BlinkScore {
  int frames = 0;
  int listed = 0;        // blinks in the truth
  int found = 0;         // listed blinks with a detection within +-1 frame
  int false_alarms = 0;  // detection runs touching no listed or ignored range (+-1 frame)
  std::vector<FrameRange> missed;
  std::vector<FrameRange> false_alarm_runs;
};

// `closed[i]`: the detector's answer for frame i.
BlinkScore score_blinks(const std::vector<bool>& closed, const BlinkTruth& truth);

// Per frame, whether `estimator` reports either eye inside a blink on the
// faces `tracker` tracks (the estimator's user is reset when the track is
// lost). Requires `gray` CV_8UC1 frames of one clip and their times.
std::vector<bool> detect_blinks(FaceTracker& tracker, ExpressionEstimator& estimator,
                                const std::vector<cv::Mat>& gray,
                                const std::vector<std::int64_t>& time_us);

}  // namespace toonface::tracker
