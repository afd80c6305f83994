// `toonface eval-expression`: the figures issue 4 asks for, recomputed from
// the committed models on the shared data.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/stats.hpp"
#include "daemon/assemble.hpp"
#include "daemon/clip_frames.hpp"
#include "daemon/commands.hpp"
#include "daemon/config.hpp"
#include "daemon/expression_commands.hpp"
#include "daemon/logging.hpp"
#include "tracker/blink_evaluation.hpp"
#include "tracker/expression_estimator.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/expression_training.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;
using tracker::kEmotionCount;
using tracker::kEmotionNames;

int fail(const std::string& message) {
  print_error(message);
  return kExitFailure;
}

struct StageCosts {
  std::vector<double> stage_ms;  // features, SVMs, measures
  std::vector<double> smile_ms;  // smile_features() + the smile SVM only
};

// Per face, on held-out GENKI crops enlarged like the training data.
Result<StageCosts> stage_costs_ms(const std::string& genki_dir, tracker::FaceTracker& face_tracker,
                                  tracker::ExpressionEstimator estimator,
                                  const tracker::SmileModel& smile) {
  StageCosts costs;
  for (int i = 5; i <= 4000; i += 25) {
    char name[32];
    std::snprintf(name, sizeof name, "file%04d.jpg", i);
    const cv::Mat gray = cv::imread((fs::path(genki_dir) / name).string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) continue;
    cv::Mat work;
    cv::resize(gray, work, cv::Size(256, 256), 0, 0, cv::INTER_CUBIC);
    const auto faces = face_tracker.find_faces(work, tracker::StillFraming::kGenkiCrop);
    if (faces.empty()) continue;
    const auto start = std::chrono::steady_clock::now();
    const tracker::Expression e =
        estimator.estimate(work, faces.front().landmarks, faces.front().pose);
    const auto smile_start = std::chrono::steady_clock::now();
    const double score = smile.score(tracker::smile_features(work, faces.front().landmarks));
    const auto end = std::chrono::steady_clock::now();
    costs.stage_ms.push_back(
        std::chrono::duration<double, std::milli>(smile_start - start).count());
    costs.smile_ms.push_back(std::chrono::duration<double, std::milli>(end - smile_start).count());
    if (e.smile_pct < 0 || score < 0) return Error{"unreachable"};
  }
  return costs;
}

// The blink measure (tracker/blink_evaluation.hpp) on each listed clip, with
// the goals tests/tracker/blink_test.cpp holds it to.
std::optional<Error> print_blinks(const std::string& data, const std::string& smile_path) {
  for (const tracker::BlinkTruth& truth : tracker::webcam_blink_truth()) {
    auto frames = read_clip((fs::path(data) / truth.clip).string());
    if (!frames.ok()) return frames.error();
    const std::vector<cv::Mat>& gray = frames->gray;
    const std::vector<std::int64_t>& time_us = frames->time_us;
    // A fresh track and user per clip, as in a new session.
    auto face_tracker = tracker::FaceTracker::create(tracker_settings(default_config().tracker));
    if (!face_tracker) return face_tracker.error();
    auto estimator = tracker::ExpressionEstimator::load({smile_path, ""});
    if (!estimator) return estimator.error();
    const tracker::BlinkScore s = tracker::score_blinks(
        tracker::detect_blinks(**face_tracker, *estimator, gray, time_us), truth);
    std::string missed;
    for (const auto& b : s.missed)
      missed += " " + std::to_string(b.first) + "-" + std::to_string(b.last);
    std::printf(
        "blinks %s (%d frames): %d of %d found within +-1 frame%s, %d false alarm(s)  goal: all "
        "found, <= 2 false alarms\n",
        truth.clip.c_str(), s.frames, s.found, s.listed,
        missed.empty() ? "" : (" (missed" + missed + ")").c_str(), s.false_alarms);
  }
  return std::nullopt;
}

}  // namespace

int run_eval_expression(const EvalExpressionArgs& args) {
  const std::string data = args.data_dir.empty() ? default_data_dir() : args.data_dir;
  if (data.empty()) {
    fail("eval-expression: no data folder (give --data DIR or set TOONFACE_DATA)");
    return kExitUsage;
  }
  if (!fs::is_directory(data))
    return fail(data + ": data folder not found (give --data or set TOONFACE_DATA)");
  const std::string models = args.models_dir.empty() ? default_models_dir() : args.models_dir;
  const std::string genki = (fs::path(data) / "smile" / "genki4k").string();
  const std::string ck = (fs::path(data) / "expressions" / "ckplus48").string();
  tracker::TrackerSettings settings;
  settings.pose_model_path = default_config().tracker.pose_model_path;
  auto face_tracker = tracker::FaceTracker::create(settings);
  if (!face_tracker) return fail(face_tracker.error().message);

  const std::string smile_path = (fs::path(models) / "smile_svm.json").string();
  const std::string emotion_path = (fs::path(models) / "emotion_svm.json").string();
  const auto on = [&](const char* part) {
    return args.only.empty() ||
           std::find(args.only.begin(), args.only.end(), part) != args.only.end();
  };
  auto smile = tracker::SmileModel::load(smile_path);
  if (!smile) return fail(smile.error().message);
  Result<std::vector<tracker::GenkiSample>> held_out = std::vector<tracker::GenkiSample>{};
  if (on("smile") || on("tight"))
    held_out = tracker::load_genki_samples(genki, **face_tracker, tracker::SplitPart::kHeldOutOnly,
                                           1, true);
  if (!held_out) return fail(held_out.error().message);
  if (on("smile")) {
    const tracker::SmileEvaluation se = tracker::evaluate_smile(*smile, *held_out);
    const tracker::SmileFitInfo& fit = smile->fit();
    std::printf("smile model %s: %s C=%g gamma=%g, %d support vectors, logistic gain %.3f\n",
                smile_path.c_str(), fit.kernel.c_str(), fit.c, fit.gamma,
                smile->support_vector_count(), smile->logistic_gain());
    std::printf("smile: 5-fold CV accuracy (training part, %d crops) %.4f\n", fit.train_count,
                fit.cv_accuracy);
    std::printf(
        "smile: held-out GENKI-4K (%d crops): accuracy %.4f, ROC AUC %.4f "
        "(recorded %.4f, %.4f; goal >= 0.90, >= 0.95)\n",
        se.count, se.accuracy, se.auc, fit.held_out_accuracy, fit.held_out_auc);
    std::printf("smile: mean score of held-out non-smiling faces by tracker yaw:\n");
    for (const auto& bin : se.neutral_by_yaw) {
      std::printf("  yaw [%+4.0f, %+4.0f) deg: %4d faces, mean smile %5.1f\n", bin.low_deg,
                  bin.low_deg + 10, bin.count, bin.mean_score);
    }
  }
  if (on("costs")) {
    auto estimator = tracker::ExpressionEstimator::load(
        {smile_path, fs::exists(emotion_path) ? emotion_path : std::string()});
    if (!estimator) return fail(estimator.error().message);
    auto costs = stage_costs_ms(genki, **face_tracker, *estimator, *smile);
    if (!costs) return fail(costs.error().message);
    std::printf(
        "expression stage per face (features + smile SVM + emotion SVM + measures): "
        "median %.3f ms over %zu faces\n",
        median(costs->stage_ms), costs->stage_ms.size());
    std::printf("smile per face (features + SVM): median %.3f ms (goal < 0.5 ms)\n",
                median(costs->smile_ms));
  }
  std::fflush(stdout);
  if (on("blinks"))
    if (auto failed = print_blinks(data, smile_path)) return fail(failed->message);
  std::fflush(stdout);

  if (on("rest")) {
    auto rest = tracker::measure_population_rest(genki, **face_tracker);
    if (!rest) return fail(rest.error().message);
    const tracker::RawMeasures& m = rest->medians;
    const tracker::RawMeasures shipped = tracker::NeutralCalibration::population_neutral();
    std::printf(
        "population rest (GENKI-4K non-smiling, |yaw| < 20, every 5th file, %d faces): eye "
        "aspect %.3f %.3f, brows %.3f %.3f, mouth gap %.3f, mouth width %.3f | in the code %.3f "
        "%.3f, %.3f %.3f, %.3f, %.3f\n",
        rest->faces, m.ear_left, m.ear_right, m.brow_left, m.brow_right, m.mouth_gap, m.mouth_width,
        shipped.ear_left, shipped.ear_right, shipped.brow_left, shipped.brow_right,
        shipped.mouth_gap, shipped.mouth_width);
  }
  if (on("channels") || on("tight")) {
    // The avatar's channels as a still gives them: the trackers above run
    // without the expression models (the models' own figures).
    tracker::TrackerSettings with_models = settings;
    with_models.smile_model_path = smile_path;
    with_models.emotion_model_path = fs::exists(emotion_path) ? emotion_path : std::string();
    auto channel_tracker = tracker::FaceTracker::create(with_models);
    if (!channel_tracker) return fail(channel_tracker.error().message);
    for (const tracker::CkFit fit : {tracker::CkFit::kDetectorFirst, tracker::CkFit::kCropIsTheFace,
                                     tracker::CkFit::kGenkiFraming}) {
      if (!on("channels")) break;
      auto channels = tracker::evaluate_ck_channels(ck, **channel_tracker, fit);
      if (!channels) return fail(channels.error().message);
      const tracker::CkChannelEvaluation& c = *channels;
      std::printf(
          "channels on CK+48 (48 px crops enlarged to 256 px; %d pictures, %d fitted in a "
          "detector's box, %d with the crop taken as the face%s): brow separates surprise (%d) "
          "from happy, sadness, anger, disgust, contempt (%d) with AUC %.3f (goal >= 0.90); smile "
          "separates happy (%d) from the rest (%d) with AUC %.3f (goal >= 0.95)\n",
          c.pictures, c.fitted_in_detector_box, c.pictures - c.fitted_in_detector_box,
          fit == tracker::CkFit::kCropIsTheFace  ? ", box searched as --assume-face does"
          : fit == tracker::CkFit::kGenkiFraming ? ", in GENKI's framing (the baseline)"
                                                 : "",
          c.brow_positives, c.brow_negatives, c.brow_surprise_auc, c.smile_positives,
          c.smile_negatives, c.smile_happy_auc);
    }
    if (on("tight")) {
      auto tight = tracker::evaluate_tight_smile(genki, **channel_tracker, *held_out);
      if (!tight) return fail(tight.error().message);
      std::printf(
          "smile on tight crops (held-out GENKI-4K cut to its landmarks, 64 px, %d crops): AUC "
          "%.3f as the face, box searched | baseline GENKI's framing %.3f; on the %d the "
          "detectors find: searched %.3f, detector's box %.3f; GENKI's own crops: searched %.3f, "
          "GENKI's framing %.3f\n",
          tight->crops, tight->auc_searched, tight->auc_genki_framing, tight->detected,
          tight->auc_searched_on_detected, tight->auc_detected, tight->auc_genki_crops_searched,
          tight->auc_genki_crops_framed);
      std::fflush(stdout);
    }
  }

  if (!on("emotions")) return kExitOk;
  if (!fs::exists(emotion_path)) {
    std::printf("emotions: %s missing, skipped\n", emotion_path.c_str());
    return kExitOk;
  }
  auto emotion = tracker::EmotionModel::load(emotion_path);
  if (!emotion) return fail(emotion.error().message);
  auto ck_held =
      tracker::load_ck_samples(ck, **face_tracker, tracker::SplitPart::kHeldOutOnly, true);
  if (!ck_held) return fail(ck_held.error().message);
  const tracker::EmotionEvaluation ee = tracker::evaluate_emotions(*emotion, *ck_held);
  const tracker::EmotionFitInfo& efit = emotion->fit();
  std::printf("emotions %s: %s C=%g gamma=%g; CV accuracy (by subject) %.4f\n",
              emotion_path.c_str(), efit.kernel.c_str(), efit.c, efit.gamma, efit.cv_accuracy);
  std::printf(
      "emotions: held-out subjects (%d images): accuracy %.4f (recorded %.4f), "
      "median cost %.3f ms\n",
      ee.count, ee.accuracy, efit.held_out_accuracy, ee.median_cost_ms);
  std::printf("  %-9s %6s   confusion (rows true, columns predicted)\n", "class", "acc");
  for (int t = 0; t < kEmotionCount; ++t) {
    std::printf("  %-9s %6.3f  ", kEmotionNames[t], ee.class_accuracy[static_cast<size_t>(t)]);
    for (int p = 0; p < kEmotionCount; ++p)
      std::printf(" %4d", ee.confusion[static_cast<size_t>(t)][static_cast<size_t>(p)]);
    std::printf("\n");
  }
  return kExitOk;
}

}  // namespace toonface::daemon
