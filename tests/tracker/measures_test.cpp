// Pose ratios and expression measures on synthetic landmark sets, whose
// true values are known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/expression_measures.hpp"
#include "tracker/geometric_pose.hpp"
#include "tracker/pose_model.hpp"

namespace toonface::tracker {
namespace {

struct SyntheticFace {
  double eye_half_height_px = 4.5;  // EAR = this / 15
  double mouth_gap_px = 0;
  double mouth_half_width_px = 25;
  double corner_lift_px = 0;
  double nose_dx_px = 0;  // nose tip offset toward the image's right

  // Eyes 60 px apart at y = 100, mouth at y = 170; the points the measures
  // do not read stay at the face centre.
  Landmarks build() const {
    Landmarks l;
    l.points_px.fill(cv::Point2f(130, 135));
    const auto eye = [&](int first, float cx) {
      const float h = static_cast<float>(eye_half_height_px);
      const cv::Point2f pts[6] = {{cx - 15, 100}, {cx - 5, 100 - h}, {cx + 5, 100 - h},
                                  {cx + 15, 100}, {cx + 5, 100 + h}, {cx - 5, 100 + h}};
      for (int i = 0; i < 6; ++i) l.points_px[first + i] = pts[i];
    };
    eye(36, 100);
    eye(42, 160);
    l.points_px[30] = cv::Point2f(130 + static_cast<float>(nose_dx_px), 140);
    const float w = static_cast<float>(mouth_half_width_px);
    const float lift = static_cast<float>(corner_lift_px);
    l.points_px[48] = cv::Point2f(130 - w, 170 - lift);
    l.points_px[54] = cv::Point2f(130 + w, 170 - lift);
    l.points_px[62] = cv::Point2f(130, 170 - static_cast<float>(mouth_gap_px) / 2);
    l.points_px[66] = cv::Point2f(130, 170 + static_cast<float>(mouth_gap_px) / 2);
    return l;
  }
};

// Rotated clockwise on screen by `deg` about `c` (image y points down).
Landmarks rotated(const Landmarks& in, double deg, cv::Point2f c, double scale = 1) {
  const double a = deg * M_PI / 180;
  Landmarks out;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const cv::Point2f d = in.points_px[i] - c;
    out.points_px[i] =
        c + cv::Point2f(static_cast<float>(scale * (std::cos(a) * d.x - std::sin(a) * d.y)),
                        static_cast<float>(scale * (std::sin(a) * d.x + std::cos(a) * d.y)));
  }
  return out;
}

TEST(EyeOpenness, GrowsMonotonicallyFromClosedToOpen) {
  double previous = -1;
  for (double h = 0; h <= 6; h += 0.5) {
    SyntheticFace f;
    f.eye_half_height_px = h;
    const Expression e = measure_expression(f.build());
    EXPECT_NEAR(eye_aspect_ratio(f.build(), 36), h / 15, 1e-6);
    EXPECT_GE(e.eye_open_left, previous);
    EXPECT_DOUBLE_EQ(e.eye_open_left, e.eye_open_right);
    previous = e.eye_open_left;
  }
  SyntheticFace closed;
  closed.eye_half_height_px = 1;  // EAR 0.067
  SyntheticFace open;
  open.eye_half_height_px = 4.5;  // EAR 0.30
  EXPECT_EQ(measure_expression(closed.build()).eye_open_left, 0.0);
  EXPECT_NEAR(measure_expression(open.build()).eye_open_left, 1.0, 1e-6);
}

TEST(MouthOpen, GrowsWithTheInnerLipGapAndIsClamped) {
  double previous = -1;
  for (double gap = 0; gap <= 60; gap += 5) {
    SyntheticFace f;
    f.mouth_gap_px = gap;
    const double open = measure_expression(f.build()).mouth_open;
    EXPECT_GE(open, previous);
    EXPECT_LE(open, 1.0);
    previous = open;
  }
  EXPECT_EQ(previous, 1.0);
}

TEST(Smile, GrowsWithMouthWidthAndCornerLift) {
  SyntheticFace neutral;
  SyntheticFace wide = neutral;
  wide.mouth_half_width_px = 30;
  SyntheticFace lifted = wide;
  lifted.corner_lift_px = 6;
  const double s0 = measure_expression(neutral.build()).smile_pct;
  const double s1 = measure_expression(wide.build()).smile_pct;
  const double s2 = measure_expression(lifted.build()).smile_pct;
  EXPECT_LT(s0, s1);
  EXPECT_LT(s1, s2);
  EXPECT_GE(s0, 0);
  EXPECT_LE(s2, 100);
  // Head roll alone is not a smile.
  EXPECT_NEAR(measure_expression(rotated(neutral.build(), 20, {130, 135})).smile_pct, s0, 1e-3);
}

TEST(PoseRatios, RollIsTheEyeLineAngleAndRatiosIgnoreRotationAndScale) {
  SyntheticFace f;
  f.nose_dx_px = -6;
  const PoseRatios upright = measure_pose_ratios(f.build());
  ASSERT_TRUE(upright.valid);
  EXPECT_NEAR(upright.eye_line_deg, 0, 1e-6);
  EXPECT_NEAR(upright.rp, 40.0 / 70.0, 1e-6);
  EXPECT_NEAR(upright.ry, -6.0 / 60.0, 1e-6);
  // Upright, the eye line is perpendicular to the eye-mouth line: both frames agree.
  EXPECT_NEAR(upright.rp_eye, upright.rp, 1e-6);
  EXPECT_NEAR(upright.ry_eye, upright.ry, 1e-6);
  const PoseRatios turned = measure_pose_ratios(rotated(f.build(), 15, {130, 135}, 1.7));
  EXPECT_NEAR(turned.eye_line_deg, 15, 1e-3);
  EXPECT_NEAR(turned.rp, upright.rp, 1e-4);
  EXPECT_NEAR(turned.ry, upright.ry, 1e-4);
  EXPECT_NEAR(turned.rp_eye, upright.rp_eye, 1e-4);
  EXPECT_NEAR(turned.ry_eye, upright.ry_eye, 1e-4);
}

TEST(PoseRatios, DegenerateShapeIsInvalidAndGivesZeroPose) {
  Landmarks all_same;
  all_same.points_px.fill(cv::Point2f(5, 5));
  EXPECT_FALSE(measure_pose_ratios(all_same).valid);
  const HeadPose pose = estimate_pose(all_same, PoseMapping{});
  EXPECT_EQ(pose.yaw_deg, 0);
  EXPECT_EQ(pose.roll_deg, 0);
}

TEST(PoseMappingSigns, NoseTowardTheImageLeftIsPositiveYaw) {
  Result<PoseModel> model = load_pose_model(testing::pose_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  SyntheticFace left, right;
  left.nose_dx_px = -10;
  right.nose_dx_px = 10;
  EXPECT_GT(estimate_pose(left.build(), model->mapping).yaw_deg, 5);
  EXPECT_LT(estimate_pose(right.build(), model->mapping).yaw_deg, -5);
}

TEST(AssumeFace, TightCropGivesOneFaceWithLandmarksInside) {
  TOONFACE_REQUIRE_DATA(path, "smile/genki4k/file0001.jpg");
  cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE), big;
  ASSERT_FALSE(gray.empty());
  cv::resize(gray, big, cv::Size(256, 256));
  const std::vector<Face> faces =
      testing::still_tracker().find_faces(big, StillFraming::kGenkiCrop);
  ASSERT_EQ(faces.size(), 1u);
  int inside = 0;
  for (const auto& p : faces[0].landmarks.points_px) inside += cv::Rect(0, 0, 256, 256).contains(p);
  EXPECT_GE(inside, 60);
  // Eyes above the nose above the mouth: a face, not a scramble.
  const auto& p = faces[0].landmarks.points_px;
  EXPECT_LT(p[36].y, p[30].y);
  EXPECT_LT(p[30].y, p[57].y);
}

}  // namespace
}  // namespace toonface::tracker
