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
  // The same two ratios in the frame of the eye line, which stays level in
  // the image when the head pitches and turns (the eyes share their height
  // and depth); the eye-mouth line tilts when both happen. ry_eye: the nose
  // tip's offset along the eye line from the eye midpoint / the eye
  // distance; rp_eye: its offset perpendicular to the eye line (down for an
  // upright face) / the mouth midpoint's.
  double ry_eye = 0;
  double rp_eye = 0;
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

// Version 1's mapping: yaw and pitch quadratic in (Ry, Rp), fitted by
// regressing the angle on the ratios. Kept to measure against: a regression
// of the angle shrinks it toward GENKI's narrow range (docs/pose.md), and
// its parabola turns over beyond the range it was fitted on.
struct QuadraticPoseMapping {
  PoseFeatures yaw_deg = {0, -120, 0, 0, 0, 0};
  PoseFeatures pitch_deg = {60, 0, -150, 0, 0, 0};
  double roll_gain = 1;
  double roll_offset_deg = 0;
};

// Guarantees: all-zero pose when the ratios are not valid.
HeadPose map_pose(const PoseRatios& ratios, const QuadraticPoseMapping& mapping);

// The mapping from ratios to angles (model version 2, docs/pose.md): each
// ratio's forward model, inverted; it reads the eye-line ratios (ry_eye,
// rp_eye). The nose tip stands in front of the eyes: a turn by yaw moves it
// along the eye line by its depth * sin(yaw) while the eye distance shrinks
// by cos(yaw), so Ry is linear in tan(yaw). Yaw turns about the image
// vertical after the pitch (face.hpp), and pitching brings the tip (below
// the eyes) nearer or farther, so its depth there is d cos(pitch) + h
// sin(pitch): Ry = ry_at_zero + tan(yaw) * (ry_per_tan_yaw * cos(pitch) +
// ry_per_tan_yaw_sin_pitch * sin(pitch)). Yaw moves no point vertically,
// so Rp is linear in tan(pitch) alone (to first order: the mouth's own
// depth adds a term in tan(pitch) * Rp, which made the synthetic test of
// pose_range_test.cpp worse, perspective dominating it); the eye line turns
// with the roll.
// The default is an uncalibrated guess for use without a model file; the
// real one comes from models/pose_geometric.json.
struct PoseMapping {
  double ry_at_zero = 0;          // Ry of a face at yaw 0
  double ry_per_tan_yaw = -0.48;  // dRy / dtan(yaw) at pitch 0 (< 0: the tip moves left)
  double ry_per_tan_yaw_sin_pitch = 0;
  double rp_at_zero = 0.4;
  double rp_per_tan_pitch = -0.38;  // dRp / dtan(pitch) (< 0: the tip rises)
  double eye_line_at_zero_deg = 0;  // eye-line angle = at_zero + per_roll * roll
  double eye_line_per_roll = 1;
};

// Guarantees: all-zero pose when the ratios are not valid; |yaw|, |pitch| <
// 90 deg (the arctangent never saturates inside that range).
HeadPose map_pose(const PoseRatios& ratios, const PoseMapping& mapping);

template <class Mapping>
HeadPose estimate_pose(const Landmarks& landmarks, const Mapping& mapping) {
  return map_pose(measure_pose_ratios(landmarks), mapping);
}

}  // namespace toonface::tracker
