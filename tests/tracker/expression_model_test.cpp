// The committed smile and emotion models (models/*.json): they load, they
// reproduce the held-out figures recorded in them on the shared data, and
// damaged files are refused with one clear line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "tests/support/data_dir.hpp"
#include "tests/support/process.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/emotion_model.hpp"
#include "tracker/expression_training.hpp"
#include "tracker/smile_model.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

std::string model_path(const std::string& name) {
  return (testing::source_dir() / "models" / name).string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A copy of `source` with one substring replaced, in the test's temp dir.
std::string damaged_copy(const std::string& source, const std::string& from, const std::string& to,
                         const std::string& name) {
  std::string text = read_text(source);
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  static const testing::TempDir dir;  // this process's, removed at exit
  const std::string path = dir / name;
  std::ofstream(path) << text;
  return path;
}

const std::vector<GenkiSample>& genki_held_out() {
  static const std::vector<GenkiSample> samples = [] {
    const std::string dir = (testing::data_dir() / "smile" / "genki4k").string();
    auto loaded = load_genki_samples(dir, testing::still_tracker(), SplitPart::kHeldOutOnly);
    EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : loaded.error().message);
    return loaded.ok() ? std::move(loaded).value() : std::vector<GenkiSample>{};
  }();
  return samples;
}

TEST(SmileModel, CommittedModelReproducesItsHeldOutFigures) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k/labels.txt");
  auto model = SmileModel::load(model_path("smile_svm.json"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  const SmileEvaluation e = evaluate_smile(*model, genki_held_out());
  std::printf("smile held-out: %d crops, accuracy %.4f (recorded %.4f), AUC %.4f (recorded %.4f)\n",
              e.count, e.accuracy, model->fit().held_out_accuracy, e.auc,
              model->fit().held_out_auc);
  EXPECT_EQ(e.count, model->fit().held_out_count);
  EXPECT_NEAR(e.accuracy, model->fit().held_out_accuracy, 0.005);
  EXPECT_NEAR(e.auc, model->fit().held_out_auc, 0.003);
}

TEST(SmileModel, SmilingFacesScoreHigherThanNeutralOnes) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k/labels.txt");
  auto model = SmileModel::load(model_path("smile_svm.json"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  // A fixed sample: every 4th held-out crop.
  std::vector<double> smiling, neutral;
  const auto& samples = genki_held_out();
  for (size_t i = 0; i < samples.size(); i += 4) {
    (samples[i].smiling ? smiling : neutral).push_back(model->score(samples[i].features));
  }
  ASSERT_GE(smiling.size(), 50u);
  ASSERT_GE(neutral.size(), 50u);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("smile score medians: smiling %.1f (%zu), not smiling %.1f (%zu)\n", median(smiling),
              smiling.size(), median(neutral), neutral.size());
  EXPECT_GT(median(smiling), 70);
  EXPECT_LT(median(neutral), 30);
  for (double s : smiling) EXPECT_TRUE(s >= 0 && s <= 100);
}

TEST(SmileModel, YawBinsCoverEveryNonSmilingFace) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k/labels.txt");
  auto model = SmileModel::load(model_path("smile_svm.json"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  const SmileEvaluation e = evaluate_smile(*model, genki_held_out());
  int neutral = 0;
  for (const GenkiSample& s : genki_held_out()) neutral += s.smiling == 0;
  int binned = 0;
  for (const SmileEvaluation::YawBin& bin : e.neutral_by_yaw) {
    std::printf("yaw [%+4.0f, %+4.0f): %3d non-smiling faces, mean smile %5.1f\n", bin.low_deg,
                bin.low_deg + 10, bin.count, bin.mean_score);
    EXPECT_EQ(std::fmod(bin.low_deg, 10.0), 0.0);
    EXPECT_TRUE(bin.mean_score >= 0 && bin.mean_score <= 100);
    binned += bin.count;
  }
  EXPECT_EQ(binned, neutral);
  EXPECT_GE(e.neutral_by_yaw.size(), 2u);
}

// The training augmentation: the mirrored crop's landmarks, refitted, sit
// where the original's mirror images are (face units: x -> -x, 48 <-> 54).
TEST(GenkiSamples, MirroredFeaturesAreTheMirrorImage) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k/labels.txt");
  const std::string dir = (testing::data_dir() / "smile" / "genki4k").string();
  auto samples = load_genki_samples(dir, testing::still_tracker(), SplitPart::kAll, 97, false,
                                    Mirroring::kTrainingPart);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  int checked = 0;
  std::vector<double> errors;
  for (const GenkiSample& s : *samples) {
    if (s.held_out) {
      EXPECT_TRUE(s.mirrored_features.empty());
      continue;
    }
    ASSERT_EQ(s.mirrored_features.size(), s.features.size());
    // Features 0..39: points 48..67 (x, y); 48 is index 0, 54 is index 12.
    errors.push_back(std::abs(s.mirrored_features[0] + s.features[12]) +
                     std::abs(s.mirrored_features[1] - s.features[13]));
    ++checked;
  }
  ASSERT_GE(checked, 20);
  std::sort(errors.begin(), errors.end());
  std::printf("mirrored mouth corner: median error %.3f face units (%d crops)\n",
              errors[errors.size() / 2], checked);
  EXPECT_LT(errors[errors.size() / 2], 0.05);
}

// score() on real held-out faces: above 50 exactly where the SVM says
// smile, below where it says not, and never falling as the decision value
// rises.
TEST(SmileModel, ScoreIsFiftyAtTheBoundaryAndMonotonic) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k/labels.txt");
  auto model = SmileModel::load(model_path("smile_svm.json"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  std::vector<std::pair<double, double>> by_decision;  // (decision value, score)
  for (const GenkiSample& s : genki_held_out())
    by_decision.emplace_back(model->decision_value(s.features), model->score(s.features));
  ASSERT_GE(by_decision.size(), 100u);
  std::sort(by_decision.begin(), by_decision.end());
  int smiles = 0;
  for (size_t i = 0; i < by_decision.size(); ++i) {
    const auto [d, score] = by_decision[i];
    EXPECT_EQ(score > 50, d > 0) << "decision value " << d << ", score " << score;
    smiles += d > 0;
    if (i > 0) {
      EXPECT_GE(score, by_decision[i - 1].second) << "decision value " << d;
    }
  }
  // Both sides of the boundary are exercised, and the scale is used.
  EXPECT_GT(smiles, 20);
  EXPECT_LT(smiles, static_cast<int>(by_decision.size()) - 20);
  EXPECT_LT(by_decision.front().second, 25);
  EXPECT_GT(by_decision.back().second, 75);
}

TEST(SmileModel, RefusesAWrongVersion) {
  const std::string path = damaged_copy(model_path("smile_svm.json"), "\"version\": 1",
                                        "\"version\": 7", "smile_v7.json");
  auto model = SmileModel::load(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
  EXPECT_NE(model.error().message.find("version 7, expected 1"), std::string::npos)
      << model.error().message;
}

TEST(SmileModel, RefusesAWrongFeatureCount) {
  const std::string path = damaged_copy(model_path("smile_svm.json"), "\"count\": 40",
                                        "\"count\": 41", "smile_features.json");
  auto model = SmileModel::load(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
  EXPECT_NE(model.error().message.find("617 features, expected 616"), std::string::npos)
      << model.error().message;
}

TEST(SmileModel, RefusesAnotherFormat) {
  auto model = SmileModel::load(model_path("pose_geometric.json"));
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find("expected \"toonface-smile-svm\""), std::string::npos)
      << model.error().message;
}

TEST(EmotionModel, CommittedModelReproducesItsHeldOutFigures) {
  TOONFACE_REQUIRE_DATA(ck, "expressions/ckplus48/anger");
  auto model = EmotionModel::load(model_path("emotion_svm.json"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  const std::string dir = (testing::data_dir() / "expressions" / "ckplus48").string();
  auto samples = load_ck_samples(dir, testing::still_tracker(), SplitPart::kHeldOutOnly);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  const EmotionEvaluation e = evaluate_emotions(*model, *samples);
  std::printf("emotions held-out: %d images, accuracy %.4f (recorded %.4f)\n", e.count, e.accuracy,
              model->fit().held_out_accuracy);
  EXPECT_EQ(e.count, model->fit().held_out_count);
  EXPECT_NEAR(e.accuracy, model->fit().held_out_accuracy, 0.01);
  // Well above the 1/6 of guessing.
  EXPECT_GT(e.accuracy, 0.5);
  const Emotions p = model->probabilities(samples->front().features);
  double sum = 0;
  for (double v : p.p) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-6);
}

TEST(EmotionModel, RefusesAWrongVersion) {
  const std::string path = damaged_copy(model_path("emotion_svm.json"), "\"version\": 1",
                                        "\"version\": 0", "emotion_v0.json");
  auto model = EmotionModel::load(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find("version 0, expected 1"), std::string::npos)
      << model.error().message;
}

TEST(RocAuc, MatchesHandCountedPairs) {
  // Pairs (pos, neg): (0.9,0.1) (0.9,0.5) (0.4,0.1) (0.4,0.5) -> 3 of 4 ordered.
  EXPECT_DOUBLE_EQ(roc_auc({0.9, 0.4, 0.1, 0.5}, {1, 1, 0, 0}), 0.75);
  EXPECT_DOUBLE_EQ(roc_auc({0.5, 0.5}, {1, 0}), 0.5);
}

}  // namespace
}  // namespace toonface::tracker
