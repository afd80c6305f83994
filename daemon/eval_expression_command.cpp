// `toonface eval-expression`: the figures issue 4 asks for, recomputed from
// the committed models on the shared data.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/commands.hpp"
#include "daemon/config.hpp"
#include "daemon/expression_commands.hpp"
#include "tracker/expression_estimator.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/expression_training.hpp"

namespace toonface::daemon {
namespace {

namespace fs = std::filesystem;
using tracker::kEmotionCount;
using tracker::kEmotionNames;

int fail(const std::string& message) {
  std::fprintf(stderr, "toonface: %s\n", message.c_str());
  return kExitFailure;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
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
    const auto faces = face_tracker.find_faces(work, true);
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

}  // namespace

int run_eval_expression(const EvalExpressionArgs& args) {
  const std::string data = args.data_dir.empty() ? default_data_dir() : args.data_dir;
  if (data.empty()) {
    fail("eval-expression: no data folder (give --data DIR or set TOONFACE_DATA)");
    return kExitUsage;
  }
  const std::string models = args.models_dir.empty() ? default_models_dir() : args.models_dir;
  const std::string genki = (fs::path(data) / "smile" / "genki4k").string();
  const std::string ck = (fs::path(data) / "expressions" / "ckplus48").string();
  tracker::TrackerSettings settings;
  settings.pose_model_path = default_config().tracker.pose_model_path;
  auto face_tracker = tracker::FaceTracker::create(settings);
  if (!face_tracker) return fail(face_tracker.error().message);

  const std::string smile_path = (fs::path(models) / "smile_svm.json").string();
  const std::string emotion_path = (fs::path(models) / "emotion_svm.json").string();
  auto smile = tracker::SmileModel::load(smile_path);
  if (!smile) return fail(smile.error().message);
  auto held_out =
      tracker::load_genki_samples(genki, **face_tracker, tracker::SplitPart::kHeldOutOnly, 1, true);
  if (!held_out) return fail(held_out.error().message);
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
