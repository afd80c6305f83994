// Value types the tracker produces. Pixel coordinates are 0-based pixel
// centres of the analysed image; landmarks are in iBUG 68-point order.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <vector>

namespace toonface::tracker {

inline constexpr int kLandmarkCount = 68;

struct Landmarks {
  std::array<cv::Point2f, kLandmarkCount> points_px{};
};

// Degrees. yaw > 0: the face turns toward the image's left (the subject's
// right); pitch > 0: chin up; roll > 0: head tilts clockwise in the image.
struct HeadPose {
  double yaw_deg = 0;
  double pitch_deg = 0;
  double roll_deg = 0;
};

// Local expression measures, E = E_mouth + E_eye_l + E_eye_r in the paper.
// "left"/"right" are as seen in the image.
// Basic-emotion probabilities (sum 1) in the order anger, disgust, fear,
// joy, sadness, surprise (tracker/emotion_model.hpp: kEmotionNames).
inline constexpr int kEmotionCount = 6;
struct Emotions {
  std::array<double, kEmotionCount> p{1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6, 1.0 / 6};
};

struct Expression {
  double smile_pct = 0;      // 0 (neutral) .. 100 (laugh)
  double eye_open_left = 1;  // 0 closed .. 1 open
  double eye_open_right = 1;
  double mouth_open = 0;  // 0 closed .. 1 wide open
  // The measures below come from tracker/expression_estimator.hpp; each is
  // 0..1 relative to the user's neutral face (0 = neutral).
  double brow_raise_left = 0;
  double brow_raise_right = 0;
  double mouth_wide = 0;
  bool blink_left = false;  // this frame is inside a blink of that eye
  bool blink_right = false;
  Emotions emotions;
};

struct Face {
  cv::Rect box_px;
  // How much the tracker trusts this fit, 0..1 (shape plausibility, fit
  // quality, image contrast; see tracker/fit_check.hpp).
  double confidence = 0;
  Landmarks landmarks;
  HeadPose pose;
  Expression expression;
};

// What the tracker publishes for each analysed frame.
struct FaceState {
  std::int64_t capture_time_us = 0;
  std::uint64_t frame_sequence = 0;
  bool tracked = false;
  // How much the tracker trusts this frame's fit, 0..1 (shape plausibility,
  // fit quality, image contrast; see tracker/fit_check.hpp). 0 when not
  // tracked.
  double confidence = 0;
  Face face;  // meaningful only when tracked
};

}  // namespace toonface::tracker
