#include "tracker/still_finder.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "common/check.hpp"
#include "common/stopwatch.hpp"
#include "tracker/expression_measures.hpp"
#include "tracker/fit_check.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::tracker {
namespace {

// Where dlib's detector puts its box inside a tight face crop, as fractions
// of the crop (assume_face): the medians over 356 GENKI-4K crops (OpenCV
// Haar boxes, every 10th file, enlarged to 256 px) where dlib found the face.
// The shape predictor only works well on boxes framed like its training boxes.
constexpr double kCropBoxLeft = 0.070;
constexpr double kCropBoxTop = 0.164;
constexpr double kCropBoxWidth = 0.844;
constexpr double kCropBoxHeight = 0.844;

// A crop taken as the face (kCropIsTheFace) is searched with dlib's HOG
// detector, padded by this share of its side on every side (repeating its
// border): the detector's window needs context around a face, so the
// detectors miss a face that fills the crop (AFW faces cut at their
// outermost points: 71 of 341 missed), but padded, a window is found in
// nearly every crop (eval -m 11, docs/tracker.md).
constexpr double kCropPadShare = 0.25;
// Weak detections count: the crop is known to hold a face, so the best
// window of a plausible size and place is the face even below dlib's usual
// threshold of 0.
constexpr double kCropDetectThreshold = -0.8;
// Plausible: a box of 0.45-1.15 of the crop's shorter side whose centre lies
// within a quarter of that side of the crop's centre (face data sets cut
// their crops around the face with margins of 0-60%).
constexpr double kCropBoxMinShare = 0.45, kCropBoxMaxShare = 1.15, kCropCentreShare = 0.25;

}  // namespace

cv::Rect genki_crop_box(const cv::Size& crop) {
  return {static_cast<int>(std::lround(kCropBoxLeft * crop.width)),
          static_cast<int>(std::lround(kCropBoxTop * crop.height)),
          static_cast<int>(std::lround(kCropBoxWidth * crop.width)),
          static_cast<int>(std::lround(kCropBoxHeight * crop.height))};
}

StillFaceFinder::StillFaceFinder(std::shared_ptr<const TrackerModels> models,
                                 StillDetector detector, const TrackerSettings& settings)
    : models_(std::move(models)), detector_(std::move(detector)), settings_(settings) {
  TOONFACE_CHECK(models_ != nullptr, "StillFaceFinder needs models");
}

std::vector<Face> StillFaceFinder::find_faces(const cv::Mat& gray, StillFraming framing) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "find_faces needs an 8-bit grey image");
  timing_ = {};
  const auto still_expression = [&](const Face& face) {
    return models_->expression
               ? models_->expression->estimate_still(gray, face.landmarks, face.pose)
               : measure_expression(face.landmarks);
  };
  std::vector<Face> faces;
  if (framing != StillFraming::kFindFaces) {
    cv::Rect box = genki_crop_box(gray.size());
    Landmarks fit;
    if (framing == StillFraming::kCropIsTheFace) {
      // Searched and fitted in the padded crop: a face cut at the crop's
      // edge gets a box past it, where the fitter reads the repeated border.
      const int pad = static_cast<int>(std::lround(kCropPadShare * std::max(gray.cols, gray.rows)));
      const cv::Point shift(pad, pad);
      cv::Mat padded;
      cv::copyMakeBorder(gray, padded, pad, pad, pad, pad, cv::BORDER_REPLICATE);
      if (std::optional<cv::Rect> found = search_crop_box(padded, gray.size(), shift))
        box = *found - shift;
      fit = fit_both_ways(padded, box + shift);
      for (cv::Point2f& p : fit.points_px) p -= cv::Point2f(shift);
    } else {
      fit = timed_fit(gray, box);
    }
    const CheckedFit c = check_fit(*models_, settings_.clamp_sigma, gray, fit);
    faces.push_back(make_face(gray, box, plausible_shape(*models_, c)));
    faces.back().confidence = c.confidence;
    faces.back().expression = still_expression(faces.back());
    return faces;
  }
  // Later stages only when the earlier ones found nobody: they cost more
  // and bring more false positives for the shape model to reject.
  for (int stage = 0; stage < kStillStageCount && faces.empty(); ++stage) {
    for (const StillCandidate& candidate : detector_.detect(gray, stage)) {
      const CheckedFit c =
          check_fit(*models_, settings_.clamp_sigma, gray, fit_candidate(gray, candidate));
      if (c.confidence < settings_.min_confidence) continue;
      Face face = make_face(gray, candidate.box_px, plausible_shape(*models_, c));
      face.confidence = c.confidence;
      // One face per person: candidates from several detectors overlap.
      const cv::Rect2d b = landmark_bounds(face.landmarks);
      const bool duplicate = std::any_of(faces.begin(), faces.end(), [&](const Face& f) {
        const cv::Rect2d o = landmark_bounds(f.landmarks);
        return (b & o).area() > 0.5 * std::min(b.area(), o.area());
      });
      if (duplicate) continue;
      face.expression = still_expression(face);
      faces.push_back(face);
    }
  }
  std::stable_sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) {
    return landmark_bounds(a.landmarks).area() > landmark_bounds(b.landmarks).area();
  });
  return faces;
}

// The best-scoring HOG window of a plausible size and place, in `padded`'s
// pixels: `crop` placed at `offset` in it. None: keep GENKI's framing.
std::optional<cv::Rect> StillFaceFinder::search_crop_box(const cv::Mat& padded,
                                                         const cv::Size& crop,
                                                         const cv::Point& offset) {
  const double side = std::min(crop.width, crop.height);
  const cv::Point2d centre(offset.x + crop.width / 2.0, offset.y + crop.height / 2.0);
  std::optional<cv::Rect> best;
  double best_score = 0;
  for (const FaceDetector::Scored& d :
       crop_detector_.detect_scored(padded, 0, kCropDetectThreshold)) {
    const cv::Rect& b = d.box;
    const double dx = b.x + b.width / 2.0 - centre.x, dy = b.y + b.height / 2.0 - centre.y;
    if (b.width < kCropBoxMinShare * side || b.width > kCropBoxMaxShare * side) continue;
    if (std::abs(dx) > kCropCentreShare * side || std::abs(dy) > kCropCentreShare * side) continue;
    if (!best || d.score > best_score) best = b, best_score = d.score;
  }
  return best;
}

Landmarks StillFaceFinder::timed_fit(const cv::Mat& gray, const cv::Rect& box) {
  const Stopwatch timer;
  Landmarks l = models_->fitter.fit(gray, box);
  timing_.landmarks_ms += timer.elapsed_ms();
  return l;
}

// The mean of the fit and the mirrored fit of the mirror image (test-time
// augmentation; the predictor's errors are partly asymmetric). Video does
// without it: it doubles the fit's cost.
Landmarks StillFaceFinder::fit_both_ways(const cv::Mat& gray, const cv::Rect& box) {
  const Landmarks direct = timed_fit(gray, box);
  cv::Mat mirrored;
  cv::flip(gray, mirrored, 1);
  const cv::Rect mirrored_box(gray.cols - box.x - box.width, box.y, box.width, box.height);
  const Landmarks m = timed_fit(mirrored, mirrored_box);
  Landmarks mean;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const cv::Point2f& q = m.points_px[static_cast<size_t>(mirror_index()[static_cast<size_t>(i)])];
    const cv::Point2f back(static_cast<float>(gray.cols - 1) - q.x, q.y);
    mean.points_px[static_cast<size_t>(i)] =
        0.5f * (direct.points_px[static_cast<size_t>(i)] + back);
  }
  return mean;
}

// A rotated candidate is fitted upright in a rotated copy of the image (the
// predictor was trained on upright faces) and turned back.
Landmarks StillFaceFinder::fit_candidate(const cv::Mat& gray, const StillCandidate& candidate) {
  if (candidate.rotation_deg == 0) return fit_both_ways(gray, candidate.box_px);
  const cv::Point2f centre(gray.cols / 2.0f, gray.rows / 2.0f);
  const cv::Mat forward = cv::getRotationMatrix2D(centre, candidate.rotation_deg, 1.0);
  cv::Mat rotated;
  cv::warpAffine(gray, rotated, forward, gray.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  Landmarks l = fit_both_ways(rotated, candidate.box_in_rotated_px);
  cv::Mat back;
  cv::invertAffineTransform(forward, back);
  for (auto& p : l.points_px) {
    const double x =
        back.at<double>(0, 0) * p.x + back.at<double>(0, 1) * p.y + back.at<double>(0, 2);
    const double y =
        back.at<double>(1, 0) * p.x + back.at<double>(1, 1) * p.y + back.at<double>(1, 2);
    p = cv::Point2f(static_cast<float>(x), static_cast<float>(y));
  }
  return l;
}

Face StillFaceFinder::make_face(const cv::Mat& gray, const cv::Rect& box,
                                const Landmarks& landmarks) {
  Face face;
  face.box_px = box;
  face.landmarks = landmarks;
  const Stopwatch timer;
  face.pose = head_pose(*models_, settings_, gray.size(), landmarks);
  timing_.estimate_ms += timer.elapsed_ms();
  return face;
}

}  // namespace toonface::tracker
