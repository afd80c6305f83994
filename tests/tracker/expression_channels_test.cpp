// Issue 14: the avatar's expression channels as the tracker measures them
// on stills: CK+48's expressions told apart by the brow and smile channels,
// and the population rest in the code still what GENKI-4K measures.
#include <gtest/gtest.h>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/expression_measures.hpp"
#include "tracker/expression_training.hpp"

namespace toonface::tracker {
namespace {

std::unique_ptr<FaceTracker> tracker_with_expression_models() {
  TrackerSettings settings;
  settings.pose_model_path = testing::pose_model_path();
  settings.smile_model_path = (testing::source_dir() / "models" / "smile_svm.json").string();
  settings.emotion_model_path = (testing::source_dir() / "models" / "emotion_svm.json").string();
  auto created = FaceTracker::create(settings);
  EXPECT_TRUE(created.ok()) << (created.ok() ? "" : created.error().message);
  return created.ok() ? std::move(created).value() : nullptr;
}

// Every 3rd picture of each class (327 of 981); `toonface eval-expression`
// prints all of them (brow 0.94, smile 0.996 there).
TEST(ExpressionChannels, BrowsTellSurpriseAndTheSmileTellsHappyOnCkPlus) {
  TOONFACE_REQUIRE_DATA(ck, "expressions/ckplus48");
  auto tracker = tracker_with_expression_models();
  ASSERT_TRUE(tracker);
  auto r = evaluate_ck_channels(ck, *tracker, CkFit::kDetectorFirst, 3);
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf(
      "CK+48 every 3rd: %d pictures (%d in a detector's box); brow AUC %.3f, smile AUC %.3f\n",
      r->pictures, r->fitted_in_detector_box, r->brow_surprise_auc, r->smile_happy_auc);
  EXPECT_GE(r->pictures, 320);
  EXPECT_GE(r->brow_surprise_auc, 0.90);
  EXPECT_GE(r->smile_happy_auc, 0.95);
}

// A quarter of the held-out GENKI-4K crops (every 4th file) cut tight (to its landmarks, through
// 64 px): taken as the face with the box searched, the smile scores as it
// does where a detector finds the face, and far better than in GENKI's
// framing. eval-expression on all 781: 0.955 searched, 0.810 framed; on the
// 573 the detectors find 0.982 searched, 0.984 their box; on GENKI's own
// crops 0.963 searched, 0.958 framed.
TEST(ExpressionChannels, TightCropsSmileAsDetectedFacesDo) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k");
  auto tracker = tracker_with_expression_models();
  ASSERT_TRUE(tracker);
  auto held_out = load_genki_samples(genki, *tracker, SplitPart::kHeldOutOnly, 4);
  ASSERT_TRUE(held_out.ok()) << held_out.error().message;
  auto r = evaluate_tight_smile(genki, *tracker, *held_out);
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf(
      "tight GENKI crops: %d, AUC searched %.3f, framed %.3f; detected %d: searched %.3f, "
      "detector %.3f; GENKI's crops: searched %.3f, framed %.3f\n",
      r->crops, r->auc_searched, r->auc_genki_framing, r->detected, r->auc_searched_on_detected,
      r->auc_detected, r->auc_genki_crops_searched, r->auc_genki_crops_framed);
  EXPECT_GE(r->crops, 140);
  EXPECT_GE(r->auc_searched, 0.93);
  EXPECT_GE(r->auc_searched, r->auc_genki_framing + 0.08);
  EXPECT_GE(r->auc_searched_on_detected, r->auc_detected - 0.01);
  EXPECT_GE(r->auc_genki_crops_searched, r->auc_genki_crops_framed - 0.01);
}

// A still, and a new user's first frames, are measured against these.
TEST(ExpressionChannels, ThePopulationRestInTheCodeIsWhatGenkiMeasures) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k");
  auto tracker = tracker_with_expression_models();
  ASSERT_TRUE(tracker);
  auto r = measure_population_rest(genki, *tracker, 10);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const RawMeasures code = NeutralCalibration::population_neutral();
  EXPECT_GE(r->faces, 150);
  EXPECT_NEAR(r->medians.ear_left, code.ear_left, 0.02);
  EXPECT_NEAR(r->medians.ear_right, code.ear_right, 0.02);
  EXPECT_NEAR(r->medians.brow_left, code.brow_left, 0.02);
  EXPECT_NEAR(r->medians.brow_right, code.brow_right, 0.02);
  EXPECT_NEAR(r->medians.mouth_gap, code.mouth_gap, 0.02);
  EXPECT_NEAR(r->medians.mouth_width, code.mouth_width, 0.02);
}

}  // namespace
}  // namespace toonface::tracker
