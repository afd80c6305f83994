// First-cut geometric expression measures (the SVM smile regressor of the
// seed paper is a later issue). Pure functions of the 68 iBUG points.
#pragma once

#include <deque>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "tracker/face.hpp"

namespace toonface::tracker {

// Eye aspect ratio of one eye's six points p0..p5 (iBUG 36-41 or 42-47):
// (|p1-p5| + |p2-p4|) / (2 |p0-p3|). About 0.3 open, below 0.15 closed.
// first_index: 36 (image-left eye) or 42 (image-right eye). Returns 0 for a
// degenerate eye (corners on top of each other).
double eye_aspect_ratio(const Landmarks& landmarks, int first_index);

// EAR 0.10 -> 0, 0.30 -> 1, linear, clamped to [0, 1].
double eye_openness_from_ear(double ear);

// Inner-lip gap (points 62-66) over the eye-centre distance, before mapping.
double mouth_gap_ratio(const Landmarks& landmarks);

// Guarantees: smile in [0, 100], the other measures in [0, 1]; a degenerate
// shape (eyes on top of each other) gives the neutral Expression{}.
Expression measure_expression(const Landmarks& landmarks);

// Issue 4: the measures the avatar maps, each made comparable across head
// yaw, then normalized per user by NeutralCalibration.
//
// Yaw: the eye-distance unit shrinks with cos(yaw) while vertical distances
// do not, so every vertical measure is multiplied by cos(yaw) (|yaw| capped
// at 45 deg).
struct RawMeasures {
  bool valid = false;
  double ear_left = 0, ear_right = 0;  // eye aspect ratio x cos(yaw)
  // Brow above the eye corners' line, face units x cos(yaw): from the image
  // (brows_in_image) where it can be read, else from the landmarks.
  double brow_left = 0, brow_right = 0;
  double mouth_gap = 0;    // inner-lip gap (62-66), face units x cos(yaw)
  double mouth_width = 0;  // corner distance (48-54), face units
};
RawMeasures raw_measures(const Landmarks& landmarks, const HeadPose& pose);

// The brows' height found in the image, not in the landmarks: dlib's fit
// keeps the brows near their usual place when they rise far (on video14 at
// 9 s it puts them lower while they rise by a third). Above each eye, the
// grey level is averaged along lines parallel to the eye corners' line,
// across the middle of the brow, from 0.12 to 0.72 eye distances up; the
// brow is the deepest dark band of that profile (darker than skin above and
// below it). Heights in eye-centre distances above the corners' line, not
// yet multiplied by cos(yaw). A side further than kBrowAsymmetry above the
// other is held to it: one brow far above the other is more often a dark
// patch (hair, a shadow) than a raised brow.
// Requires `gray` CV_8UC1, the image the landmarks are in. nullopt when the
// search region leaves the image or the profile has no dark band.
struct BrowHeights {
  double left = 0, right = 0;
};
inline constexpr double kBrowAsymmetry = 0.08;
std::optional<BrowHeights> brows_in_image(const cv::Mat& gray, const Landmarks& landmarks);

// raw_measures() with the brows from the image where they can be read.
RawMeasures raw_measures(const cv::Mat& gray, const Landmarks& landmarks, const HeadPose& pose);

// The user's rest, only where people really differ: how open the eyes are,
// how high the brows sit, the mouth's gap and width at rest. (The smile and
// the emotions are scored by models trained on many people and stay
// absolute.) Estimated from a long window of the user's recent frames facing
// the camera (|yaw| < 20 deg), not from the first seconds, so someone who
// grins or raises his brows at the start is not taken to rest that way:
// - eyes: the median of the frames outside blinks;
// - brows and mouth width: the median (a raise or a grin is the exception);
// - mouth gap: the 20th percentile (people talk, but close the mouth at
//   times).
// The window holds the last kWindow usable frames, so the rest follows slow
// changes (distance, lighting) and forgets an old expression. Until
// kProvisionalFrames have been seen, population values measured on GENKI-4K's
// non-smiling faces. One per tracked user; reset() on a new user or on
// request (recalibration).
class NeutralCalibration {
 public:
  static constexpr int kWindow = 450;  // 15 s at 30 fps, 30 s at 15 fps
  static constexpr int kProvisionalFrames = 5;
  static constexpr double kMouthGapPercentile = 0.2;
  // Guarantees: neutral() is defined from the first call on.
  void update(const RawMeasures& m, const HeadPose& pose, bool eyes_open);
  const RawMeasures& neutral() const { return neutral_; }
  bool calibrated() const { return static_cast<int>(window_.size()) >= kProvisionalFrames; }
  void reset();
  static RawMeasures population_neutral();

 private:
  struct Sample {
    RawMeasures m;
    bool eyes_open = true;
  };
  RawMeasures neutral_ = population_neutral();
  std::deque<Sample> window_;
  std::vector<double> scratch_;  // update()'s, kept so a frame allocates nothing
};

// Per-eye blink state with hysteresis on openness relative to neutral:
// closed below kCloseRatio, open again above kOpenRatio.
class BlinkDetector {
 public:
  static constexpr double kCloseRatio = 0.65;
  static constexpr double kOpenRatio = 0.8;
  // ratio: EAR / neutral EAR. Returns whether the eye is inside a blink.
  bool update(double ratio);
  void reset() { closed_ = false; }

 private:
  bool closed_ = false;
};

// Above this |yaw| the far eye's landmarks are too unreliable to tell its
// state from the near eye's: both eyes report their mean (no winks), with
// a linear blend from kWinkYawStartDeg.
inline constexpr double kWinkYawStartDeg = 15;
inline constexpr double kWinkYawEndDeg = 25;

// The normalized measures of one frame (eyes, brows, mouth; not the smile or
// emotions). `neutral`: the user's calibration.
struct NormalizedMeasures {
  double eye_ratio_left = 1, eye_ratio_right = 1;  // EAR / neutral, yaw-coupled
  double eye_open_left = 1, eye_open_right = 1;    // 0..1
  double brow_raise_left = 0, brow_raise_right = 0;
  double mouth_open = 0, mouth_wide = 0;
};
NormalizedMeasures normalize_measures(const RawMeasures& m, const RawMeasures& neutral,
                                      const HeadPose& pose);

}  // namespace toonface::tracker
