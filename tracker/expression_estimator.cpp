#include "tracker/expression_estimator.hpp"

#include "tracker/emotion_model.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/smile_model.hpp"

namespace toonface::tracker {

ExpressionEstimator::ExpressionEstimator(std::shared_ptr<const SmileModel> smile,
                                         std::shared_ptr<const EmotionModel> emotion)
    : smile_(std::move(smile)), emotion_(std::move(emotion)) {}

Result<ExpressionEstimator> ExpressionEstimator::load(const ExpressionModelPaths& paths) {
  Result<SmileModel> smile = SmileModel::load(paths.smile_model_path);
  if (!smile) return smile.error();
  std::shared_ptr<const EmotionModel> emotion;
  if (!paths.emotion_model_path.empty()) {
    Result<EmotionModel> loaded = EmotionModel::load(paths.emotion_model_path);
    if (!loaded) return loaded.error();
    emotion = std::make_shared<const EmotionModel>(std::move(loaded).value());
  }
  return ExpressionEstimator(std::make_shared<const SmileModel>(std::move(smile).value()),
                             std::move(emotion));
}

Expression ExpressionEstimator::model_outputs(const cv::Mat& gray,
                                              const Landmarks& landmarks) const {
  Expression e;
  const std::vector<float> smile_x = smile_features(gray, landmarks);
  if (smile_x.empty()) return e;
  e.smile_pct = smile_->score(smile_x);
  if (emotion_) {
    const std::vector<float> emotion_x = emotion_features(gray, landmarks);
    if (!emotion_x.empty()) e.emotions = emotion_->probabilities(emotion_x);
  }
  return e;
}

namespace {

void apply(const NormalizedMeasures& n, Expression& e) {
  e.eye_open_left = n.eye_open_left;
  e.eye_open_right = n.eye_open_right;
  e.brow_raise_left = n.brow_raise_left;
  e.brow_raise_right = n.brow_raise_right;
  e.mouth_open = n.mouth_open;
  e.mouth_wide = n.mouth_wide;
}

}  // namespace

Expression ExpressionEstimator::estimate(const cv::Mat& gray, const Landmarks& landmarks,
                                         const HeadPose& pose) {
  const RawMeasures raw = raw_measures(gray, landmarks, pose);
  if (!raw.valid) return {};
  Expression e = model_outputs(gray, landmarks);
  const NormalizedMeasures n = normalize_measures(raw, calibration_.neutral(), pose);
  apply(n, e);
  e.blink_left = blink_left_.update(n.eye_ratio_left);
  e.blink_right = blink_right_.update(n.eye_ratio_right);
  calibration_.update(raw, pose, !e.blink_left && !e.blink_right);
  return e;
}

Expression ExpressionEstimator::estimate_still(const cv::Mat& gray, const Landmarks& landmarks,
                                               const HeadPose& pose) const {
  const RawMeasures raw = raw_measures(gray, landmarks, pose);
  if (!raw.valid) return {};
  Expression e = model_outputs(gray, landmarks);
  apply(normalize_measures(raw, NeutralCalibration::population_neutral(), pose), e);
  return e;
}

void ExpressionEstimator::reset_user() {
  calibration_.reset();
  blink_left_.reset();
  blink_right_.reset();
}

}  // namespace toonface::tracker
