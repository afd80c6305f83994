#include "tracker/fit_check.hpp"

#include <algorithm>
#include <opencv2/core.hpp>

namespace toonface::tracker {
namespace {

// Image contrast (grey-level standard deviation inside the face's bounds)
// below which no face can be there (a black or covered frame), and above
// which contrast raises no doubt. A dim webcam face measures 20-40.
constexpr double kContrastNone = 4.0;
constexpr double kContrastFull = 10.0;

// 1 up to `good`, falling linearly to 0 at `bad`.
double ramp_down(double value, double good, double bad) {
  if (value <= good) return 1;
  if (value >= bad) return 0;
  return (bad - value) / (bad - good);
}

double contrast_inside(const cv::Mat& gray, const cv::Rect2d& bounds) {
  const cv::Rect r = cv::Rect(bounds) & cv::Rect(0, 0, gray.cols, gray.rows);
  if (r.area() < 16) return 0;
  cv::Scalar mean, sd;
  cv::meanStdDev(gray(r), mean, sd);
  return sd[0];
}

double inside_share(const Landmarks& landmarks, const cv::Size& image) {
  int inside = 0;
  for (const auto& p : landmarks.points_px)
    if (p.x >= 0 && p.y >= 0 && p.x < image.width && p.y < image.height) ++inside;
  return static_cast<double>(inside) / kLandmarkCount;
}

}  // namespace

cv::Rect2d landmark_bounds(const Landmarks& landmarks) {
  float x0 = landmarks.points_px[0].x, x1 = x0, y0 = landmarks.points_px[0].y, y1 = y0;
  for (const auto& p : landmarks.points_px) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

CheckedFit check_fit(const TrackerModels& models, double clamp_sigma, const cv::Mat& gray,
                     Landmarks raw) {
  CheckedFit c;
  const cv::Rect2d bounds = landmark_bounds(raw);
  double confidence = ramp_down(-contrast_inside(gray, bounds), -kContrastFull, -kContrastNone);
  confidence *= ramp_down(-inside_share(raw, gray.size()), -0.9, -0.6);
  if (models.pdm) {
    const PointDistributionModel& pdm = *models.pdm;
    ShapeParams p = project(pdm, raw);
    const double d2 = mahalanobis2(pdm, p.modes);
    const double res = residual_rms(p);
    confidence *= ramp_down(d2, pdm.mahalanobis2_p99, 3 * pdm.mahalanobis2_p99);
    confidence *= ramp_down(res, pdm.residual_rms_p99, 3 * pdm.residual_rms_p99);
    p.modes = clamp_modes(pdm, clamp_sigma, std::move(p.modes));
    c.params = std::move(p);
  }
  c.raw = std::move(raw);
  c.confidence = confidence;
  return c;
}

Landmarks plausible_shape(const TrackerModels& models, const CheckedFit& fit) {
  return fit.params ? reconstruct(*models.pdm, *fit.params) : fit.raw;
}

HeadPose head_pose(const TrackerModels& models, const TrackerSettings& settings,
                   const cv::Size& image, const Landmarks& landmarks) {
  if (models.face3d && settings.pose_estimator == PoseEstimator::kPnp) {
    return estimate_pose_pnp(*models.face3d, landmarks, image,
                             settings.focal_width_ratio * image.width);
  }
  return estimate_pose(landmarks, models.pose_mapping);
}

}  // namespace toonface::tracker
