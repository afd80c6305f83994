// Expression of one tracked face (issue 4): the SVM smile score, per-eye
// openness and blinks, brows, mouth open/wide (normalized per user) and the
// basic-emotion probabilities.
//
// How the tracker uses it: one ExpressionEstimator per FaceTracker, loaded in
// FaceTracker::create(); in track(), after the landmarks and pose of a
// frame, `face.expression = estimator.estimate(gray, face.landmarks,
// face.pose)`; when the track is lost, `estimator.reset_user()`. For
// stills (find_faces), `estimate_still()`, which keeps no state.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

#include "common/result.hpp"
#include "tracker/expression_measures.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

class SmileModel;
class EmotionModel;

struct ExpressionModelPaths {
  std::string smile_model_path;    // models/smile_svm.json; required
  std::string emotion_model_path;  // models/emotion_svm.json; empty: uniform emotions
};

// Not thread-safe (per-user state); owned by the track thread. Copies share
// the immutable models but not the user state.
class ExpressionEstimator {
 public:
  // Errors name the model file and the problem (wrong format or version,
  // feature layout or count, malformed).
  static Result<ExpressionEstimator> load(const ExpressionModelPaths& paths);

  // `gray`: CV_8UC1, the image the landmarks are in; `pose` from the same
  // frame. Updates the user's neutral calibration and blink state.
  // Guarantees: smile in [0, 100], the other measures in [0, 1], emotions
  // sum to 1; a degenerate shape gives Expression{}.
  Expression estimate(const cv::Mat& gray, const Landmarks& landmarks, const HeadPose& pose);

  // A single picture: population neutral values, no blink state.
  Expression estimate_still(const cv::Mat& gray, const Landmarks& landmarks,
                            const HeadPose& pose) const;

  // A new user, or the same after the track was lost.
  void reset_user();
  bool calibrated() const { return calibration_.calibrated(); }

 private:
  ExpressionEstimator(std::shared_ptr<const SmileModel> smile,
                      std::shared_ptr<const EmotionModel> emotion);
  Expression model_outputs(const cv::Mat& gray, const Landmarks& landmarks) const;

  std::shared_ptr<const SmileModel> smile_;
  std::shared_ptr<const EmotionModel> emotion_;
  NeutralCalibration calibration_;
  BlinkDetector blink_left_, blink_right_;
};

}  // namespace toonface::tracker
