// What the still finder and the video track do with every fit: judge it
// against the shape model and the image, and make a face of it.
#pragma once

#include <opencv2/core/mat.hpp>
#include <optional>

#include "tracker/face.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/shape_model.hpp"
#include "tracker/tracker_models.hpp"

namespace toonface::tracker {

struct CheckedFit {
  Landmarks raw;                      // as the fitter gave it
  std::optional<ShapeParams> params;  // with a shape model: its projection, modes clamped
  double confidence = 0;              // 0..1
};

// Requires `gray` CV_8UC1, the image `raw` was fitted in.
// Confidence = product of: shape plausibility (Mahalanobis distance in the
// PDM against its training 99th percentile), fit quality (the residual the
// modes cannot explain, likewise), image contrast under the face and the
// share of points inside the image. Modes are clamped to +-clamp_sigma.
CheckedFit check_fit(const TrackerModels& models, double clamp_sigma, const cv::Mat& gray,
                     Landmarks raw);

// The shape to publish: the model's clamped shape, or the raw fit without one.
Landmarks plausible_shape(const TrackerModels& models, const CheckedFit& fit);

// The pose by the estimator `settings` chooses (geometric without a 3D face).
HeadPose head_pose(const TrackerModels& models, const TrackerSettings& settings,
                   const cv::Size& image, const Landmarks& landmarks);

cv::Rect2d landmark_bounds(const Landmarks& landmarks);

}  // namespace toonface::tracker
