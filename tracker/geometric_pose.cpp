#include "tracker/geometric_pose.hpp"

#include <cmath>
#include <numbers>

namespace toonface::tracker {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

cv::Point2d mean_of(const Landmarks& landmarks, int first, int count) {
  cv::Point2d sum(0, 0);
  for (int i = first; i < first + count; ++i) sum += cv::Point2d(landmarks.points_px[i]);
  return sum / count;
}

}  // namespace

PoseRatios measure_pose_ratios(const Landmarks& landmarks) {
  const auto& p = landmarks.points_px;
  const cv::Point2d eye_left = mean_of(landmarks, 36, 6);   // image-left eye
  const cv::Point2d eye_right = mean_of(landmarks, 42, 6);  // image-right eye
  const cv::Point2d eye_mid = (eye_left + eye_right) * 0.5;
  // Mouth corners rather than the whole lip: opening the mouth moves the
  // lips' mean down but leaves the corners nearly in place.
  const cv::Point2d mouth_mid = (cv::Point2d(p[48]) + cv::Point2d(p[54])) * 0.5;
  const cv::Point2d nose_tip(p[30]);

  PoseRatios ratios;
  const cv::Point2d eye_vector = eye_right - eye_left;
  const cv::Point2d face_axis = mouth_mid - eye_mid;
  const double le = std::hypot(eye_vector.x, eye_vector.y);
  const double lf = std::hypot(face_axis.x, face_axis.y);
  if (le < 1e-6 || lf < 1e-6) return ratios;

  ratios.eye_line_deg = std::atan2(eye_vector.y, eye_vector.x) * kDegPerRad;
  const cv::Point2d down = face_axis / lf;
  // `down` turned a quarter counter-clockwise in image coordinates: for an
  // upright face (down = (0, 1)) this is (1, 0), the image's right.
  const cv::Point2d across(down.y, -down.x);
  const cv::Point2d nose = nose_tip - eye_mid;
  ratios.rp = nose.dot(down) / lf;
  ratios.ry = nose.dot(across) / le;
  const cv::Point2d along_eyes = eye_vector / le;
  // along_eyes turned a quarter clockwise on screen: down for an upright face.
  const cv::Point2d below_eyes(-along_eyes.y, along_eyes.x);
  const double mouth_below = face_axis.dot(below_eyes);
  if (std::abs(mouth_below) < 1e-6) return PoseRatios{};
  ratios.ry_eye = nose.dot(along_eyes) / le;
  ratios.rp_eye = nose.dot(below_eyes) / mouth_below;
  ratios.valid = true;
  return ratios;
}

PoseFeatures pose_features(const PoseRatios& r) {
  return {1.0, r.ry, r.rp, r.ry * r.ry, r.rp * r.rp, r.ry * r.rp};
}

HeadPose map_pose(const PoseRatios& ratios, const QuadraticPoseMapping& mapping) {
  HeadPose pose;
  if (!ratios.valid) return pose;
  const PoseFeatures f = pose_features(ratios);
  for (int i = 0; i < kPoseFeatureCount; ++i) {
    pose.yaw_deg += mapping.yaw_deg[i] * f[i];
    pose.pitch_deg += mapping.pitch_deg[i] * f[i];
  }
  pose.roll_deg = mapping.roll_gain * ratios.eye_line_deg + mapping.roll_offset_deg;
  return pose;
}

HeadPose map_pose(const PoseRatios& ratios, const PoseMapping& m) {
  HeadPose pose;
  if (!ratios.valid) return pose;
  const double pitch_rad = std::atan((ratios.rp_eye - m.rp_at_zero) / m.rp_per_tan_pitch);
  const double per_tan_yaw =
      m.ry_per_tan_yaw * std::cos(pitch_rad) + m.ry_per_tan_yaw_sin_pitch * std::sin(pitch_rad);
  pose.yaw_deg = std::atan((ratios.ry_eye - m.ry_at_zero) / per_tan_yaw) * kDegPerRad;
  pose.pitch_deg = pitch_rad * kDegPerRad;
  pose.roll_deg = (ratios.eye_line_deg - m.eye_line_at_zero_deg) / m.eye_line_per_roll;
  return pose;
}

}  // namespace toonface::tracker
