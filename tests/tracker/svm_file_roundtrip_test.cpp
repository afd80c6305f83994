// The committed expression models survive save() and load() unchanged: the
// fit summary both share (tracker/svm_model_file.hpp) and each one's own
// figures, and the same outputs for the same features.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "tests/support/data_dir.hpp"
#include "tests/support/process.hpp"
#include "tracker/emotion_model.hpp"
#include "tracker/expression_features.hpp"
#include "tracker/smile_model.hpp"
#include "tracker/svm_model_file.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

std::vector<float> random_features(int count) {
  std::mt19937 rng(3);
  std::normal_distribution<float> value(0.0f, 1.0f);
  std::vector<float> out(static_cast<size_t>(count));
  for (float& v : out) v = value(rng);
  return out;
}

void expect_same_summary(const SvmFitSummary& a, const SvmFitSummary& b) {
  EXPECT_EQ(a.data_description, b.data_description);
  EXPECT_EQ(a.kernel, b.kernel);
  EXPECT_EQ(a.c, b.c);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.train_count, b.train_count);
  EXPECT_EQ(a.held_out_count, b.held_out_count);
  EXPECT_EQ(a.cv_accuracy, b.cv_accuracy);
  EXPECT_EQ(a.held_out_accuracy, b.held_out_accuracy);
}

TEST(SvmFileRoundTrip, SmileModelSavesAndLoadsBackTheSame) {
  const auto original =
      SmileModel::load((testing::source_dir() / "models/smile_svm.json").string());
  ASSERT_TRUE(original.ok()) << original.error().message;
  const testing::TempDir dir;
  const fs::path copy = dir / "smile_roundtrip.json";
  ASSERT_TRUE(original->save(copy.string()).ok());
  const auto loaded = SmileModel::load(copy.string());
  fs::remove(copy);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  expect_same_summary(original->fit(), loaded->fit());
  EXPECT_EQ(original->fit().held_out_auc, loaded->fit().held_out_auc);
  EXPECT_GT(original->fit().held_out_count, 0);
  const auto features = random_features(feature_count(smile_feature_layout()));
  EXPECT_DOUBLE_EQ(original->score(features), loaded->score(features));
}

TEST(SvmFileRoundTrip, EmotionModelSavesAndLoadsBackTheSame) {
  const auto original =
      EmotionModel::load((testing::source_dir() / "models/emotion_svm.json").string());
  ASSERT_TRUE(original.ok()) << original.error().message;
  const testing::TempDir dir;
  const fs::path copy = dir / "emotion_roundtrip.json";
  ASSERT_TRUE(original->save(copy.string()).ok());
  const auto loaded = EmotionModel::load(copy.string());
  fs::remove(copy);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  expect_same_summary(original->fit(), loaded->fit());
  EXPECT_EQ(original->fit().held_out_class_accuracy, loaded->fit().held_out_class_accuracy);
  EXPECT_EQ(original->fit().held_out_confusion, loaded->fit().held_out_confusion);
  const auto features = random_features(feature_count(emotion_feature_layout()));
  const Emotions a = original->probabilities(features), b = loaded->probabilities(features);
  for (int i = 0; i < kEmotionCount; ++i)
    EXPECT_DOUBLE_EQ(a.p[static_cast<size_t>(i)], b.p[static_cast<size_t>(i)]);
}

// The emotion model predicts with one weight vector per class pair
// (SvmModel::collapsed_linear): the same decision values, so the same
// probabilities, as libsvm on the 339 support vectors of the file.
TEST(SvmCollapse, MulticlassLinearModelGivesTheFullModelsProbabilities) {
  const auto file =
      load_svm_file((testing::source_dir() / "models/emotion_svm.json").string(),
                    kEmotionModelFormat, kEmotionModelVersion, emotion_feature_layout());
  ASSERT_TRUE(file.ok()) << file.error().message;
  ASSERT_TRUE(file->svm.is_linear());
  const int dims = feature_count(emotion_feature_layout());
  const SvmModel collapsed = file->svm.collapsed_linear(dims);
  EXPECT_EQ(collapsed.support_vector_count(), kEmotionCount * (kEmotionCount - 1) / 2);
  EXPECT_GT(file->svm.support_vector_count(), 100);
  EXPECT_EQ(collapsed.labels(), file->svm.labels());
  ASSERT_TRUE(collapsed.has_probability());
  std::mt19937 rng(11);
  std::normal_distribution<float> value(0.0f, 1.0f);
  int differing_classes = 0;
  int previous = -1;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<float> x(static_cast<size_t>(dims));
    for (float& v : x) v = value(rng);
    const std::vector<double> full = file->svm.probabilities(x);
    const std::vector<double> fast = collapsed.probabilities(x);
    ASSERT_EQ(full.size(), fast.size());
    for (size_t i = 0; i < full.size(); ++i) EXPECT_NEAR(full[i], fast[i], 1e-9) << trial;
    EXPECT_EQ(file->svm.predict(x), collapsed.predict(x));
    const int predicted = file->svm.predict(x);
    differing_classes += predicted != previous ? 1 : 0;
    previous = predicted;
  }
  EXPECT_GT(differing_classes, 1) << "random inputs should not all fall in one class";
}

}  // namespace
}  // namespace toonface::tracker
