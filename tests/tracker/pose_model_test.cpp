// The pose model file: the committed one loads, broken ones are refused
// with a message naming the file.
#include "tracker/pose_model.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/tracker/tracker_fixture.hpp"
#include "tracker/neutral_pose.hpp"

namespace toonface::tracker {
namespace {

namespace fs = std::filesystem;

class PoseModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("toonface_pose_model_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The committed model with one change, written to a scratch file.
  std::string write_variant(const std::string& name, void (*edit)(nlohmann::json&)) {
    std::ifstream in(testing::pose_model_path());
    nlohmann::json doc = nlohmann::json::parse(in);
    edit(doc);
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << doc.dump();
    return path;
  }

  fs::path dir_;
};

// The neutral pose is the median of the first frames; later frames are
// reported relative to it, and it is not re-estimated.
TEST(NeutralPose, TheMedianOfTheFirstFramesIsSubtractedFromThenOn) {
  NeutralPose neutral(3);
  EXPECT_DOUBLE_EQ(neutral.apply({10, -4, 1}).yaw_deg, 10);
  EXPECT_DOUBLE_EQ(neutral.apply({30, -6, 3}).yaw_deg, 30);
  const HeadPose third = neutral.apply({20, -5, 90});  // medians: 20, -5, 3
  EXPECT_DOUBLE_EQ(third.yaw_deg, 0);
  EXPECT_DOUBLE_EQ(third.pitch_deg, 0);
  EXPECT_DOUBLE_EQ(third.roll_deg, 87);
  const HeadPose later = neutral.apply({25, 0, 3});
  EXPECT_DOUBLE_EQ(later.yaw_deg, 5);
  EXPECT_DOUBLE_EQ(later.pitch_deg, 5);
  EXPECT_DOUBLE_EQ(later.roll_deg, 0);
  EXPECT_DOUBLE_EQ(neutral.apply({-40, 0, 0}).yaw_deg, -60);
}

TEST(NeutralPose, ZeroFramesLeavesPosesAlone) {
  NeutralPose neutral(0);
  for (double yaw : {12.0, -30.0, 5.0}) EXPECT_DOUBLE_EQ(neutral.apply({yaw, 1, 2}).yaw_deg, yaw);
}

TEST_F(PoseModelFile, CommittedModelLoadsWithPlausibleCoefficients) {
  Result<PoseModel> model = load_pose_model(testing::pose_model_path());
  ASSERT_TRUE(model.ok()) << model.error().message;
  // Turning left moves the nose tip left (Ry falls) and raising the chin
  // moves it up (Rp falls); the eye line turns with the roll.
  EXPECT_LT(model->mapping.ry_per_tan_yaw, -0.2);
  EXPECT_LT(model->mapping.rp_per_tan_pitch, -0.1);
  EXPECT_NEAR(model->mapping.eye_line_per_roll, 1.0, 0.2);
  EXPECT_GT(model->fit.held_out_count, 500);
  EXPECT_GT(model->fit.held_out_mae_yaw_deg, 0);
  EXPECT_LT(model->fit.held_out_mae_yaw_deg, 8);
}

TEST_F(PoseModelFile, WrongVersionIsRefusedNamingTheFile) {
  const std::string path = write_variant("v3.json", [](nlohmann::json& d) { d["version"] = 3; });
  Result<PoseModel> model = load_pose_model(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
  EXPECT_NE(model.error().message.find("version 3"), std::string::npos) << model.error().message;
}

TEST_F(PoseModelFile, WrongFormatIsRefusedNamingTheFile) {
  const std::string path =
      write_variant("other.json", [](nlohmann::json& d) { d["format"] = "something-else"; });
  Result<PoseModel> model = load_pose_model(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
  EXPECT_NE(model.error().message.find("something-else"), std::string::npos);
}

TEST_F(PoseModelFile, MissingCoefficientIsRefused) {
  const std::string path =
      write_variant("partial.json", [](nlohmann::json& d) { d["yaw"].erase("ry_per_tan_yaw"); });
  Result<PoseModel> model = load_pose_model(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
}

TEST_F(PoseModelFile, VersionOneIsRefusedNamingTheFile) {
  // Version 1 held the quadratic mapping, whose coefficients mean something
  // else: an old file must not be read as a new one.
  const std::string path = write_variant("v1.json", [](nlohmann::json& d) { d["version"] = 1; });
  Result<PoseModel> model = load_pose_model(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
  EXPECT_NE(model.error().message.find("version 1, expected 2"), std::string::npos)
      << model.error().message;
}

TEST_F(PoseModelFile, ZeroSlopeIsRefused) {
  const std::string path =
      write_variant("flat.json", [](nlohmann::json& d) { d["pitch"]["rp_per_tan_pitch"] = 0; });
  Result<PoseModel> model = load_pose_model(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos) << model.error().message;
}

TEST_F(PoseModelFile, NotJsonIsRefused) {
  const std::string path = (dir_ / "garbage.json").string();
  std::ofstream(path) << "not json {";
  Result<PoseModel> model = load_pose_model(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().message.find(path), std::string::npos);
}

TEST_F(PoseModelFile, SaveThenLoadRoundTrips) {
  PoseModel model;
  model.mapping.ry_at_zero = 0.01;
  model.mapping.ry_per_tan_yaw = -0.5;
  model.mapping.rp_per_tan_pitch = -0.3;
  model.mapping.eye_line_per_roll = 0.9;
  model.fit.held_out_mae_pitch_deg = 4.5;
  model.fit.held_out_slope_pitch = 0.95;
  const std::string path = (dir_ / "round.json").string();
  ASSERT_TRUE(save_pose_model(path, model).ok());
  Result<PoseModel> loaded = load_pose_model(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_DOUBLE_EQ(loaded->mapping.ry_at_zero, 0.01);
  EXPECT_DOUBLE_EQ(loaded->mapping.ry_per_tan_yaw, -0.5);
  EXPECT_DOUBLE_EQ(loaded->mapping.rp_at_zero, model.mapping.rp_at_zero);
  EXPECT_DOUBLE_EQ(loaded->mapping.rp_per_tan_pitch, -0.3);
  EXPECT_DOUBLE_EQ(loaded->mapping.eye_line_per_roll, 0.9);
  EXPECT_DOUBLE_EQ(loaded->fit.held_out_mae_pitch_deg, 4.5);
  EXPECT_DOUBLE_EQ(loaded->fit.held_out_slope_pitch, 0.95);
}

TEST_F(PoseModelFile, TrackerCreateReportsABadPoseModel) {
  const std::string path = write_variant("v0.json", [](nlohmann::json& d) { d["version"] = 0; });
  TrackerSettings settings;
  settings.pose_model_path = path;
  auto tracker = FaceTracker::create(settings);
  ASSERT_FALSE(tracker.ok());
  EXPECT_NE(tracker.error().message.find(path), std::string::npos) << tracker.error().message;
}

TEST_F(PoseModelFile, TrackerCreateReportsAMissingOrCorruptShapeModel) {
  TrackerSettings settings;
  settings.shape_model_path = (dir_ / "absent.dat").string();
  auto missing = FaceTracker::create(settings);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(settings.shape_model_path), std::string::npos);

  settings.shape_model_path = (dir_ / "corrupt.dat").string();
  std::ofstream(settings.shape_model_path) << "definitely not a dlib model";
  auto corrupt = FaceTracker::create(settings);
  ASSERT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.error().message.find(settings.shape_model_path), std::string::npos)
      << corrupt.error().message;
}

}  // namespace
}  // namespace toonface::tracker
