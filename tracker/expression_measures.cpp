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
  e.smile_pct = std::clamp(15.0 + 60.0 * (0.5 * width_score + 0.5 * lift_score), 0.0, 100.0);
  return e;
}

}  // namespace toonface::tracker

namespace toonface::tracker {
namespace {

constexpr double kMaxYawDeg = 45;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Openness 0 at this fraction of the neutral EAR (a closed eye's lids still
// leave dlib's points a little apart), 1 at neutral.
constexpr double kClosedEarRatio = 0.35;
// Full brow raise / mouth widening: this fraction above neutral.
constexpr double kFullBrowRaise = 0.25;
constexpr double kFullMouthWiden = 0.25;
// Wide-open mouth: an inner-lip gap of half the eye distance above neutral.
constexpr double kFullMouthGap = 0.5;

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

cv::Point2f centre(const Landmarks& l, int first, int count) {
  cv::Point2f sum(0, 0);
  for (int i = first; i < first + count; ++i) sum += l.points_px[i];
  return sum / static_cast<float>(count);
}

}  // namespace

RawMeasures raw_measures(const Landmarks& landmarks, const HeadPose& pose) {
  const cv::Point2f eye_l = centre(landmarks, 36, 6), eye_r = centre(landmarks, 42, 6);
  const cv::Point2f u = eye_r - eye_l;
  const double d = std::hypot(u.x, u.y);
  RawMeasures m;
  if (d < 1e-6) return m;
  m.valid = true;
  const cv::Point2f v_unit(static_cast<float>(-u.y / d), static_cast<float>(u.x / d));
  const double cos_yaw = std::cos(std::clamp(pose.yaw_deg, -kMaxYawDeg, kMaxYawDeg) * kDegToRad);
  // Height along the face's own vertical, so roll does not matter.
  auto up_units = [&](cv::Point2f from, cv::Point2f to) {
    return static_cast<double>((from - to).dot(v_unit)) / d;
  };
  m.ear_left = eye_aspect_ratio(landmarks, 36) * cos_yaw;
  m.ear_right = eye_aspect_ratio(landmarks, 42) * cos_yaw;
  m.brow_left = up_units(eye_l, centre(landmarks, 17, 5)) * cos_yaw;
  m.brow_right = up_units(eye_r, centre(landmarks, 22, 5)) * cos_yaw;
  const auto& p = landmarks.points_px;
  m.mouth_gap = std::max(0.0, up_units(p[66], p[62])) * cos_yaw;
  m.mouth_width = distance(p[48], p[54]) / d;
  return m;
}

RawMeasures NeutralCalibration::population_neutral() {
  // Medians over GENKI-4K's non-smiling crops (tracker landmarks), see
  // models/README.md ("population neutral").
  RawMeasures m;
  m.valid = true;
  m.ear_left = 0.27;
  m.ear_right = 0.27;
  m.brow_left = 0.42;
  m.brow_right = 0.42;
  m.mouth_gap = 0.0;
  m.mouth_width = 0.83;
  return m;
}

void NeutralCalibration::reset() {
  neutral_ = population_neutral();
  window_.clear();
  calibrated_ = false;
}

void NeutralCalibration::update(const RawMeasures& m, const HeadPose& pose, bool eyes_open) {
  if (!m.valid || std::abs(pose.yaw_deg) >= 20) return;
  if (!calibrated_) {
    window_.push_back(m);
    // A provisional neutral from the first frames: the population values can
    // be far from this user's (a blink in the first second must count).
    if (static_cast<int>(window_.size()) < kProvisionalFrames) return;
    auto med = [&](double RawMeasures::*field) {
      std::vector<double> v;
      for (const RawMeasures& w : window_) v.push_back(w.*field);
      return median_of(v);
    };
    neutral_.ear_left = med(&RawMeasures::ear_left);
    neutral_.ear_right = med(&RawMeasures::ear_right);
    neutral_.brow_left = med(&RawMeasures::brow_left);
    neutral_.brow_right = med(&RawMeasures::brow_right);
    neutral_.mouth_gap = med(&RawMeasures::mouth_gap);
    neutral_.mouth_width = med(&RawMeasures::mouth_width);
    if (static_cast<int>(window_.size()) >= kWindow) {
      window_.clear();
      calibrated_ = true;
    }
    return;
  }
  // Lighting and distance change slowly; a blink must not drag the baseline.
  if (eyes_open) {
    constexpr double kRate = 0.01;
    neutral_.ear_left += kRate * (m.ear_left - neutral_.ear_left);
    neutral_.ear_right += kRate * (m.ear_right - neutral_.ear_right);
  }
}

bool BlinkDetector::update(double ratio) {
  if (closed_) {
    if (ratio > kOpenRatio) closed_ = false;
  } else if (ratio < kCloseRatio) {
    closed_ = true;
  }
  return closed_;
}

NormalizedMeasures normalize_measures(const RawMeasures& m, const RawMeasures& neutral,
                                      const HeadPose& pose) {
  NormalizedMeasures n;
  if (!m.valid) return n;
  auto ratio = [](double value, double base) { return base > 1e-6 ? value / base : 1.0; };
  double left = ratio(m.ear_left, neutral.ear_left);
  double right = ratio(m.ear_right, neutral.ear_right);
  const double yaw = std::abs(pose.yaw_deg);
  if (yaw > kWinkYawStartDeg) {
    const double w = std::min(1.0, (yaw - kWinkYawStartDeg) / (kWinkYawEndDeg - kWinkYawStartDeg));
    const double mean = 0.5 * (left + right);
    left = (1 - w) * left + w * mean;
    right = (1 - w) * right + w * mean;
  }
  n.eye_ratio_left = left;
  n.eye_ratio_right = right;
  n.eye_open_left = clamp01((left - kClosedEarRatio) / (1 - kClosedEarRatio));
  n.eye_open_right = clamp01((right - kClosedEarRatio) / (1 - kClosedEarRatio));
  n.brow_raise_left = clamp01((ratio(m.brow_left, neutral.brow_left) - 1) / kFullBrowRaise);
  n.brow_raise_right = clamp01((ratio(m.brow_right, neutral.brow_right) - 1) / kFullBrowRaise);
  n.mouth_open = clamp01((m.mouth_gap - neutral.mouth_gap) / kFullMouthGap);
  n.mouth_wide = clamp01((ratio(m.mouth_width, neutral.mouth_width) - 1) / kFullMouthWiden);
  return n;
}

}  // namespace toonface::tracker
