// Head pose over the whole range (issue 14): synthetic 3D faces turned to
// known angles up to 60 deg, the pose conventions, and the committed model
// against GENKI-4K's held-out labels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "tests/support/data_dir.hpp"
#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/genki.hpp"
#include "tracker/geometric_pose.hpp"
#include "tracker/pnp_pose.hpp"
#include "tracker/pose_model.hpp"
#include "tracker/pose_reference.hpp"
#include "tracker/pose_training.hpp"

namespace toonface::tracker {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

FaceModel3d committed_face() {
  auto face = load_face_model_3d((testing::source_dir() / "models" / "face3d_68.json").string());
  EXPECT_TRUE(face.ok()) << (face.ok() ? "" : face.error().message);
  return face.ok() ? *face : FaceModel3d{};
}

// The 3D face turned to `camera_relative`, its origin at `position` (model
// units, camera axes), seen by a pinhole camera centred on the image.
Landmarks project(const FaceModel3d& face, const HeadPose& camera_relative, cv::Vec3d position,
                  double focal_px, cv::Size size) {
  const cv::Matx33d r = rotation_from_pose(camera_relative);
  Landmarks l;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const cv::Vec3d p =
        r * cv::Vec3d(face.points[i].x, face.points[i].y, face.points[i].z) + position;
    l.points_px[i] =
        cv::Point2f(static_cast<float>((size.width - 1) / 2.0 + focal_px * p[0] / p[2]),
                    static_cast<float>((size.height - 1) / 2.0 + focal_px * p[1] / p[2]));
  }
  return l;
}

// A webcam-like view: 640x480, f = 640 px, the face ~110 px wide at the centre.
constexpr double kFocalPx = 640;
const cv::Size kImage(640, 480);
const cv::Vec3d kAhead(0, 0, 12);

TEST(PoseConventions, RotationRoundTripsAndYawTurnsTheNoseLeft) {
  for (const HeadPose p : {HeadPose{30, -20, 10}, HeadPose{-60, 45, -5}, HeadPose{0, 0, 0}}) {
    const HeadPose back = pose_from_rotation(rotation_from_pose(p));
    EXPECT_NEAR(back.yaw_deg, p.yaw_deg, 1e-9);
    EXPECT_NEAR(back.pitch_deg, p.pitch_deg, 1e-9);
    EXPECT_NEAR(back.roll_deg, p.roll_deg, 1e-9);
  }
  // The nose tip stands toward the camera (-z): yaw > 0 moves it to the
  // image's left, pitch > 0 (chin up) moves it up.
  const cv::Vec3d nose(0, 0, -1);
  EXPECT_LT((rotation_from_pose({30, 0, 0}) * nose)[0], -0.4);
  EXPECT_LT((rotation_from_pose({0, 30, 0}) * nose)[1], -0.4);
  // Roll > 0 is clockwise in the image (y down): x turns toward +y.
  EXPECT_GT((rotation_from_pose({0, 0, 30}) * cv::Vec3d(1, 0, 0))[1], 0.4);
}

// The rotation that turns the optical axis onto the line of sight to `at`.
cv::Matx33d look_at(const cv::Vec3d& at) {
  const cv::Vec3d axis = cv::Vec3d(0, 0, 1).cross(at / cv::norm(at));
  cv::Mat rvec = (cv::Mat_<double>(3, 1) << axis[0], axis[1], axis[2]);
  rvec *= std::asin(cv::norm(axis)) / cv::norm(axis);
  cv::Matx33d m;
  cv::Rodrigues(rvec, m);
  return m;
}

TEST(PoseConventions, AFaceLookingAtTheCameraOffCentreIsViewRelativeFrontal) {
  // At x = 4, z = 12 a face turned 18.4 deg toward the image's left looks
  // at the camera: 18.4 deg camera-relative, 0 view-relative.
  const cv::Vec3d at(4, -2, 12);
  const HeadPose camera = pose_from_rotation(look_at(at));
  EXPECT_NEAR(camera.yaw_deg, std::atan2(4.0, 12.0) * kDegPerRad, 0.1);
  const HeadPose view = view_relative_pose(camera, at);
  EXPECT_NEAR(view.yaw_deg, 0, 1e-6);
  EXPECT_NEAR(view.pitch_deg, 0, 1e-6);
  EXPECT_NEAR(view.roll_deg, 0, 1e-6);
  // line_of_sight points at the pixel the face centre projects to.
  const cv::Vec3d sight = line_of_sight(
      {(640 - 1) / 2.0 + 500 * 4 / 12.0, (480 - 1) / 2.0 - 500 * 2 / 12.0}, {640, 480}, 500);
  EXPECT_NEAR(sight[0] / sight[2], 4 / 12.0, 1e-9);
  EXPECT_NEAR(sight[1] / sight[2], -2 / 12.0, 1e-9);
}

TEST(PnpPose, RecoversSyntheticPosesToSixtyDegreesViewRelative) {
  const FaceModel3d face = committed_face();
  // Off the image centre: PnP must report the pose relative to the line of
  // sight, which is what the camera sees.
  const cv::Vec3d at(3, 1, 12);
  for (double yaw : {-60.0, -30.0, 0.0, 45.0, 60.0}) {
    for (double pitch : {-45.0, 0.0, 30.0}) {
      const HeadPose view{yaw, pitch, 5};
      const HeadPose camera = pose_from_rotation(look_at(at) * rotation_from_pose(view));
      const HeadPose got =
          estimate_pose_pnp(face, project(face, camera, at, kFocalPx, kImage), kImage, kFocalPx);
      EXPECT_NEAR(got.yaw_deg, yaw, 0.5) << yaw << " " << pitch;
      EXPECT_NEAR(got.pitch_deg, pitch, 0.5) << yaw << " " << pitch;
      EXPECT_NEAR(got.roll_deg, 5, 0.5) << yaw << " " << pitch;
    }
  }
}

// The geometric estimator's model is fitted where GENKI has data (+-20 deg)
// and must hold its slope to the edges, where version 1's parabola turned
// over (71 deg read as 23).
TEST(GeometricPose, FittedWithinTwentyDegreesHoldsToSixty) {
  const FaceModel3d face = committed_face();
  std::vector<PoseSample> narrow;
  for (double yaw = -20; yaw <= 20; yaw += 5) {
    for (double pitch = -20; pitch <= 20; pitch += 5) {
      PoseSample s;
      s.reference = {yaw, pitch, 0};
      s.landmarks = project(face, s.reference, kAhead, kFocalPx, kImage);
      narrow.push_back(s);
    }
  }
  const PoseMapping mapping = fit_pose_mapping(narrow);
  double worst_yaw = 0, worst_pitch = 0;
  for (double yaw = -60; yaw <= 60; yaw += 15) {
    for (double pitch = -45; pitch <= 45; pitch += 15) {
      const HeadPose got =
          estimate_pose(project(face, {yaw, pitch, 0}, kAhead, kFocalPx, kImage), mapping);
      worst_yaw = std::max(worst_yaw, std::abs(got.yaw_deg - yaw));
      worst_pitch = std::max(worst_pitch, std::abs(got.pitch_deg - pitch));
    }
  }
  std::printf("synthetic face, fitted on +-20 deg: worst error to +-60 yaw %.2f, +-45 pitch %.2f\n",
              worst_yaw, worst_pitch);
  // What is left is mostly perspective (the nose tip is nearer the camera),
  // which the forward models leave out.
  EXPECT_LT(worst_yaw, 4.0);
  EXPECT_LT(worst_pitch, 6.0);
}

// GENKI-4K's held-out crops against their labels. Neither estimator meets
// issue 14's slope goal here (docs/pose.md: the landmarks of the enlarged
// 64 px crops move about half as much with yaw as on video); the bounds are
// the figures of `toonface eval -m 10` with a margin, so a regression fails.
TEST(PoseOnGenki, HeldOutErrorsAndSlopesStayWithinTheirDocumentedBounds) {
  TOONFACE_REQUIRE_DATA(genki, "smile/genki4k/labels.txt");
  auto faces = load_genki_faces(std::filesystem::path(genki).parent_path().string(),
                                testing::still_tracker());
  ASSERT_TRUE(faces.ok()) << faces.error().message;
  auto model = load_pose_model(testing::pose_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  const FaceModel3d face = committed_face();
  std::vector<HeadPose> pnp, geometric, label;
  for (const GenkiFace& f : *faces) {
    if (!f.held_out) continue;
    pnp.push_back(estimate_pose_pnp(face, f.landmarks, {256, 256}, 4.0 * 256));
    geometric.push_back(estimate_pose(f.landmarks, model->mapping));
    label.push_back(f.label);
  }
  ASSERT_GT(label.size(), 700u);
  const PoseAgreement p = pose_agreement(pnp, label);
  const PoseAgreement g = pose_agreement(geometric, label);
  std::printf(
      "GENKI held out (%zu): PnP MAE %.2f %.2f %.2f slope %.2f %.2f %.2f; geometric MAE "
      "%.2f %.2f %.2f slope %.2f %.2f %.2f\n",
      label.size(), p.yaw.mae_deg, p.pitch.mae_deg, p.roll.mae_deg, p.yaw.slope, p.pitch.slope,
      p.roll.slope, g.yaw.mae_deg, g.pitch.mae_deg, g.roll.mae_deg, g.yaw.slope, g.pitch.slope,
      g.roll.slope);
  EXPECT_LT(p.yaw.mae_deg, 6.0);
  EXPECT_GT(p.yaw.slope, 0.45);
  EXPECT_LT(p.pitch.mae_deg, 7.0);
  EXPECT_GT(p.pitch.slope, 0.5);
  EXPECT_LT(p.roll.mae_deg, 2.0);
  EXPECT_GT(p.roll.slope, 0.8);
  // The geometric mapping is fitted ratio-on-angle, so its yaw and roll keep
  // their slope where GENKI has data.
  EXPECT_LT(g.yaw.mae_deg, 6.5);
  EXPECT_NEAR(g.yaw.slope, 1.0, 0.15);
  EXPECT_LT(g.roll.mae_deg, 2.0);
  EXPECT_NEAR(g.roll.slope, 1.0, 0.15);
}

}  // namespace
}  // namespace toonface::tracker
