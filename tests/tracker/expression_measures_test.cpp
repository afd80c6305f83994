// Normalization of the geometric expression measures (synthetic values
// whose expected results follow from the definitions).
#include "tracker/expression_measures.hpp"

#include <gtest/gtest.h>

namespace toonface::tracker {
namespace {

RawMeasures neutral_face() {
  RawMeasures m = NeutralCalibration::population_neutral();
  m.ear_left = m.ear_right = 0.30;
  return m;
}

TEST(ExpressionMeasures, ATurnedHeadDoesNotReadAsAWink) {
  RawMeasures m = neutral_face();
  m.ear_left = 0.12;  // the far eye's fit collapses
  const NormalizedMeasures frontal = normalize_measures(m, neutral_face(), HeadPose{0, 0, 0});
  EXPECT_LT(frontal.eye_open_left, 0.2);  // frontal: a real wink is kept
  EXPECT_NEAR(frontal.eye_open_right, 1.0, 1e-9);
  const NormalizedMeasures turned = normalize_measures(m, neutral_face(), HeadPose{30, 0, 0});
  EXPECT_NEAR(turned.eye_open_left, turned.eye_open_right, 1e-9);
}

TEST(ExpressionMeasures, NeutralFaceIsNeutralAndRaisedBrowsRead) {
  const NormalizedMeasures n = normalize_measures(neutral_face(), neutral_face(), HeadPose{});
  EXPECT_NEAR(n.eye_open_left, 1.0, 1e-9);
  EXPECT_NEAR(n.brow_raise_left, 0.0, 1e-9);
  EXPECT_NEAR(n.mouth_open, 0.0, 1e-9);
  EXPECT_NEAR(n.mouth_wide, 0.0, 1e-9);
  RawMeasures raised = neutral_face();
  raised.brow_left *= 1.2;  // half of a full raise
  raised.mouth_width *= 1.25;
  const NormalizedMeasures r = normalize_measures(raised, neutral_face(), HeadPose{});
  EXPECT_NEAR(r.brow_raise_left, 0.5, 1e-9);
  EXPECT_NEAR(r.brow_raise_right, 0.0, 1e-9);
  EXPECT_NEAR(r.mouth_wide, 1.0, 1e-9);
}

TEST(ExpressionMeasures, CalibrationTakesTheUsersMedians) {
  NeutralCalibration c;
  RawMeasures m = neutral_face();
  m.ear_left = 0.20;
  for (int i = 0; i < NeutralCalibration::kWindow; ++i) c.update(m, HeadPose{}, true);
  EXPECT_TRUE(c.calibrated());
  EXPECT_NEAR(c.neutral().ear_left, 0.20, 1e-9);
  // Turned-away frames are not used.
  NeutralCalibration turned;
  for (int i = 0; i < NeutralCalibration::kWindow; ++i) turned.update(m, HeadPose{40, 0, 0}, true);
  EXPECT_FALSE(turned.calibrated());
}

TEST(ExpressionMeasures, BlinkHysteresis) {
  BlinkDetector b;
  EXPECT_FALSE(b.update(0.9));
  EXPECT_TRUE(b.update(0.5));
  EXPECT_TRUE(b.update(0.75));  // between the thresholds: still closed
  EXPECT_FALSE(b.update(0.85));
}

}  // namespace
}  // namespace toonface::tracker
