// The seed paper's geometric head-pose estimator (Yu et al., ICVRV 2015,
// section III.B): roll from the eye line, pitch and yaw from two ratios on
// the eye-mouth line, mapped to angles by a mapping fitted on GENKI-4K.
// See docs/pose.md for how the missing figure (Lm, Ln) was read.
#pragma once

#include <array>

#include "tracker/face.hpp"

namespace toonface::tracker {

// Scale- and in-plane-rotation-invariant measurements of one face.
struct PoseRatios {
  // Angle of the line from the image-left eye centre to the image-right one,
  // clockwise in the image positive (image y points down).
  double eye_line_deg = 0;
  // Rp = Lm / Lf: the nose tip's position along the eye-mouth line, from the
  // eye midpoint (0) to the mouth midpoint (1).
  double rp = 0;
  // Ry = Ln / Le: the nose tip's signed offset across that line, positive
  // toward the image's right for an upright face.
  double ry = 0;
  // False when the eyes or the eye-mouth line are degenerate (zero length);
  // the ratios are then 0.
  bool valid = false;
};

// Pure function of the 68 iBUG points (eyes 36-47, nose tip 30, mouth
// corners 48 and 54).
PoseRatios measure_pose_ratios(const Landmarks& landmarks);

// angle_deg = dot(coefficients, pose_features(ratios)).
inline constexpr int kPoseFeatureCount = 6;
using PoseFeatures = std::array<double, kPoseFeatureCount>;
// Names as written in the model file, in feature order.
inline constexpr std::array<const char*, kPoseFeatureCount> kPoseFeatureNames = {
    "1", "ry", "rp", "ry*ry", "rp*rp", "ry*rp"};
PoseFeatures pose_features(const PoseRatios& ratios);

// The fitted mapping from ratios to angles in the project's sign convention
// (face.hpp). The default is an uncalibrated guess (roll as measured, yaw and
// pitch linear in the ratios with typical frontal offsets) for use without a
// model file; the real one comes from models/pose_geometric.json.
struct PoseMapping {
  PoseFeatures yaw_deg = {0, -120, 0, 0, 0, 0};
  PoseFeatures pitch_deg = {60, 0, -150, 0, 0, 0};
  double roll_gain = 1;
  double roll_offset_deg = 0;
};

// Guarantees: all-zero pose when the ratios are not valid.
HeadPose map_pose(const PoseRatios& ratios, const PoseMapping& mapping);

inline HeadPose estimate_pose(const Landmarks& landmarks, const PoseMapping& mapping) {
  return map_pose(measure_pose_ratios(landmarks), mapping);
}

}  // namespace toonface::tracker
