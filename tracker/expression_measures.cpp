#include "tracker/expression_measures.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/check.hpp"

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
// Full brow raise / mouth widening: this fraction above neutral. The brows
// are read from the image, whose band wanders by about +-6% on a still face
// (video14); video14's strong raise at 9 s is +50%.
constexpr double kFullBrowRaise = 0.4;
constexpr double kFullMouthWiden = 0.25;
// Wide-open mouth: an inner-lip gap of half the eye distance above neutral.
constexpr double kFullMouthGap = 0.5;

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
  const auto& q = landmarks.points_px;
  m.brow_left = up_units((q[36] + q[39]) * 0.5f, centre(landmarks, 17, 5)) * cos_yaw;
  m.brow_right = up_units((q[42] + q[45]) * 0.5f, centre(landmarks, 22, 5)) * cos_yaw;
  const auto& p = landmarks.points_px;
  m.mouth_gap = std::max(0.0, up_units(p[66], p[62])) * cos_yaw;
  m.mouth_width = distance(p[48], p[54]) / d;
  return m;
}

namespace {

constexpr double kBrowSearchFrom = 0.12;  // eye distances above the corners' line
constexpr double kBrowSearchTo = 0.72;
constexpr int kBrowProfileSteps = 60;
constexpr int kBrowProfileColumns = 11;

// One brow: first_brow 17 or 22, corners 36/39 or 42/45.
std::optional<double> brow_height(const cv::Mat& gray, const Landmarks& l, int first_brow,
                                  int corner_a, int corner_b, double eye_distance,
                                  cv::Point2f along, cv::Point2f up) {
  const auto& p = l.points_px;
  const cv::Point2f base = (p[corner_a] + p[corner_b]) * 0.5f;
  double u0 = 1e9, u1 = -1e9;
  for (int i = first_brow; i < first_brow + 5; ++i) {
    const double u = (p[i] - base).dot(along);
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
  }
  // The brow's middle 60%: its ends thin out and meet the hair or the nose.
  const double span = u1 - u0;
  u0 += 0.2 * span;
  u1 -= 0.2 * span;
  const cv::Rect image(0, 0, gray.cols, gray.rows);
  std::array<double, kBrowProfileSteps> profile{};
  for (int k = 0; k < kBrowProfileSteps; ++k) {
    const double h =
        (kBrowSearchFrom + (kBrowSearchTo - kBrowSearchFrom) * k / (kBrowProfileSteps - 1)) *
        eye_distance;
    double sum = 0;
    for (int t = 0; t < kBrowProfileColumns; ++t) {
      const double u = u0 + (u1 - u0) * t / (kBrowProfileColumns - 1);
      const cv::Point2f at = base + along * static_cast<float>(u) + up * static_cast<float>(h);
      const int x = static_cast<int>(std::floor(at.x)), y = static_cast<int>(std::floor(at.y));
      if (!image.contains({x, y}) || !image.contains({x + 1, y + 1})) return std::nullopt;
      const float fx = at.x - static_cast<float>(x), fy = at.y - static_cast<float>(y);
      const auto g = [&](int yy, int xx) { return static_cast<double>(gray.at<uchar>(yy, xx)); };
      sum += (1 - fy) * ((1 - fx) * g(y, x) + fx * g(y, x + 1)) +
             fy * ((1 - fx) * g(y + 1, x) + fx * g(y + 1, x + 1));
    }
    profile[static_cast<std::size_t>(k)] = sum / kBrowProfileColumns;
  }
  std::array<double, kBrowProfileSteps> smooth{};
  for (int k = 0; k < kBrowProfileSteps; ++k) {
    double s = 0;
    int n = 0;
    for (int j = std::max(0, k - 2); j <= std::min(kBrowProfileSteps - 1, k + 2); ++j, ++n)
      s += profile[static_cast<std::size_t>(j)];
    smooth[static_cast<std::size_t>(k)] = s / n;
  }
  // The deepest valley: the least of the brightest above and below, minus
  // the band itself. The profile's ends (the eyelid, the forehead) are
  // never one.
  int best = -1;
  double best_depth = 0;
  for (int k = 1; k < kBrowProfileSteps - 1; ++k) {
    const double below = *std::max_element(smooth.begin(), smooth.begin() + k + 1);
    const double above = *std::max_element(smooth.begin() + k, smooth.end());
    const double depth = std::min(below, above) - smooth[static_cast<std::size_t>(k)];
    if (depth > best_depth) best_depth = depth, best = k;
  }
  if (best < 0) return std::nullopt;
  return kBrowSearchFrom +
         (kBrowSearchTo - kBrowSearchFrom) * best / static_cast<double>(kBrowProfileSteps - 1);
}

}  // namespace

std::optional<BrowHeights> brows_in_image(const cv::Mat& gray, const Landmarks& landmarks) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "brows_in_image needs an 8-bit grey image");
  const cv::Point2f eye_l = centre(landmarks, 36, 6), eye_r = centre(landmarks, 42, 6);
  const cv::Point2f u = eye_r - eye_l;
  const double d = std::hypot(u.x, u.y);
  if (d < 4) return std::nullopt;  // too small a face to read brows from
  const cv::Point2f along(static_cast<float>(u.x / d), static_cast<float>(u.y / d));
  const cv::Point2f up(along.y, -along.x);
  const auto left = brow_height(gray, landmarks, 17, 36, 39, d, along, up);
  const auto right = brow_height(gray, landmarks, 22, 42, 45, d, along, up);
  if (!left || !right) return std::nullopt;
  return BrowHeights{std::min(*left, *right + kBrowAsymmetry),
                     std::min(*right, *left + kBrowAsymmetry)};
}

RawMeasures raw_measures(const cv::Mat& gray, const Landmarks& landmarks, const HeadPose& pose) {
  RawMeasures m = raw_measures(landmarks, pose);
  if (!m.valid) return m;
  if (const std::optional<BrowHeights> b = brows_in_image(gray, landmarks)) {
    const double cos_yaw = std::cos(std::clamp(pose.yaw_deg, -kMaxYawDeg, kMaxYawDeg) * kDegToRad);
    m.brow_left = b->left * cos_yaw;
    m.brow_right = b->right * cos_yaw;
  }
  return m;
}

RawMeasures NeutralCalibration::population_neutral() {
  // Medians over GENKI-4K's non-smiling crops facing the camera, brows from
  // the image: `toonface eval-expression` prints them again
  // (measure_population_rest(), tracker/expression_training.hpp).
  RawMeasures m;
  m.valid = true;
  m.ear_left = 0.30;
  m.ear_right = 0.30;
  m.brow_left = 0.30;
  m.brow_right = 0.30;
  m.mouth_gap = 0.02;
  m.mouth_width = 0.81;
  return m;
}

void NeutralCalibration::reset() {
  neutral_ = population_neutral();
  window_.clear();
}

void NeutralCalibration::update(const RawMeasures& m, const HeadPose& pose, bool eyes_open) {
  if (!m.valid || std::abs(pose.yaw_deg) >= 20) return;
  window_.push_back({m, eyes_open});
  if (static_cast<int>(window_.size()) > kWindow) window_.pop_front();
  // A provisional rest from the first frames on: the population values can
  // be far from this user's (a blink in the first second must count).
  if (static_cast<int>(window_.size()) < kProvisionalFrames) return;
  std::vector<double>& v = scratch_;
  auto quantile = [&](double RawMeasures::*field, double q, bool open_eyes_only) {
    v.clear();
    for (const Sample& w : window_)
      if (!open_eyes_only || w.eyes_open) v.push_back(w.m.*field);
    if (v.empty()) return neutral_.*field;
    const auto k = static_cast<long>(q * static_cast<double>(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  neutral_.ear_left = quantile(&RawMeasures::ear_left, 0.5, true);
  neutral_.ear_right = quantile(&RawMeasures::ear_right, 0.5, true);
  neutral_.brow_left = quantile(&RawMeasures::brow_left, 0.5, false);
  neutral_.brow_right = quantile(&RawMeasures::brow_right, 0.5, false);
  neutral_.mouth_gap = quantile(&RawMeasures::mouth_gap, kMouthGapPercentile, false);
  neutral_.mouth_width = quantile(&RawMeasures::mouth_width, 0.5, false);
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
