#include "tracker/expression_measures.hpp"

#include <algorithm>
#include <cmath>

namespace toonface::tracker {
namespace {

double distance(cv::Point2f a, cv::Point2f b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

cv::Point2f mean_of(const Landmarks& landmarks, int first, int count) {
  cv::Point2f sum(0, 0);
  for (int i = first; i < first + count; ++i) sum += landmarks.points_px[i];
  return sum / static_cast<float>(count);
}

double clamp01(double v) {
  return std::clamp(v, 0.0, 1.0);
}

// The mapping constants are the medians over every 5th GENKI-4K crop (dlib
// landmarks; 368 non-smiling, 432 smiling pictures), so those medians land
// near 15 and 75.
constexpr double kNeutralWidthRatio = 0.825;  // mouth width / eye distance
constexpr double kSmileWidthRatio = 1.01;
constexpr double kNeutralLift = 0.0;  // corner lift / eye distance
constexpr double kSmileLift = 0.10;
// An open mouth (yawn, "O") stretches the gap to about half the eye distance.
constexpr double kWideOpenGapRatio = 0.5;

}  // namespace

double eye_aspect_ratio(const Landmarks& landmarks, int first_index) {
  const auto* p = &landmarks.points_px[first_index];
  const double width = distance(p[0], p[3]);
  if (width < 1e-6) return 0;
  return (distance(p[1], p[5]) + distance(p[2], p[4])) / (2 * width);
}

double eye_openness_from_ear(double ear) {
  return clamp01((ear - 0.10) / 0.20);
}

double mouth_gap_ratio(const Landmarks& landmarks) {
  const auto& p = landmarks.points_px;
  const double eye_distance = distance(mean_of(landmarks, 36, 6), mean_of(landmarks, 42, 6));
  if (eye_distance < 1e-6) return 0;
  return distance(p[62], p[66]) / eye_distance;
}

Expression measure_expression(const Landmarks& landmarks) {
  const auto& p = landmarks.points_px;
  const cv::Point2f eye_left = mean_of(landmarks, 36, 6);
  const cv::Point2f eye_right = mean_of(landmarks, 42, 6);
  const double eye_distance = distance(eye_left, eye_right);
  if (eye_distance < 1e-6) return {};

  Expression e;
  e.eye_open_left = eye_openness_from_ear(eye_aspect_ratio(landmarks, 36));
  e.eye_open_right = eye_openness_from_ear(eye_aspect_ratio(landmarks, 42));
  e.mouth_open = clamp01(mouth_gap_ratio(landmarks) / kWideOpenGapRatio);

  // Corner lift is measured in the face's own frame so head roll does not
  // read as a smile: "up" is perpendicular to the eye line.
  const cv::Point2f eye_axis = (eye_right - eye_left) / static_cast<float>(eye_distance);
  const cv::Point2f up(eye_axis.y, -eye_axis.x);
  const cv::Point2f lip_centre = (p[62] + p[66]) * 0.5f;
  const cv::Point2f corners = (p[48] + p[54]) * 0.5f;
  const double lift = (corners - lip_centre).dot(up) / eye_distance;
  const double width = distance(p[48], p[54]) / eye_distance;

  const double width_score = (width - kNeutralWidthRatio) / (kSmileWidthRatio - kNeutralWidthRatio);
  const double lift_score = (lift - kNeutralLift) / (kSmileLift - kNeutralLift);
  // 15 at neutral, 75 at a typical smile; monotone in both measures.
  e.smile = std::clamp(15.0 + 60.0 * (0.5 * width_score + 0.5 * lift_score), 0.0, 100.0);
  return e;
}

}  // namespace toonface::tracker
