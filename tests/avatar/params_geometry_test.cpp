#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "avatar/geometry.hpp"
#include "avatar/params.hpp"
#include "avatar/rig.hpp"

namespace toonface::avatar {
namespace {

TEST(ApplyParam, SetsEachNamedParameter) {
  RigParams p;
  p = apply_param(p, "yaw", -30).value();
  p = apply_param(p, "pitch", 12.5).value();
  p = apply_param(p, "roll", 90).value();
  p = apply_param(p, "eye_open_left", 0.25).value();
  p = apply_param(p, "brow_right", 0.75).value();
  p = apply_param(p, "mouth_open", 1).value();
  p = apply_param(p, "smile", 0).value();
  EXPECT_EQ(p.yaw_deg, -30);
  EXPECT_EQ(p.pitch_deg, 12.5);
  EXPECT_EQ(p.roll_deg, 90);
  EXPECT_EQ(p.eye_open_left, 0.25);
  EXPECT_EQ(p.eye_open_right, 1);  // untouched
  EXPECT_EQ(p.brow_right, 0.75);
  EXPECT_EQ(p.brow_left, 0);
  EXPECT_EQ(p.mouth_open, 1);
}

TEST(ApplyParam, BothSidesNames) {
  const RigParams p = apply_param(apply_param({}, "eye_open", 0.3).value(), "brow", 0.6).value();
  EXPECT_EQ(p.eye_open_left, 0.3);
  EXPECT_EQ(p.eye_open_right, 0.3);
  EXPECT_EQ(p.brow_left, 0.6);
  EXPECT_EQ(p.brow_right, 0.6);
}

TEST(ApplyParam, ErrorsNameTheParameter) {
  auto bad_angle = apply_param({}, "yaw", 91);
  ASSERT_FALSE(bad_angle.ok());
  EXPECT_NE(bad_angle.error().message.find("'yaw'"), std::string::npos);
  auto bad_unit = apply_param({}, "smile", 1.5);
  ASSERT_FALSE(bad_unit.ok());
  EXPECT_NE(bad_unit.error().message.find("'smile'"), std::string::npos);
  EXPECT_FALSE(apply_param({}, "mouth_open", -0.01).ok());
  EXPECT_FALSE(apply_param({}, "pitch", std::numeric_limits<double>::quiet_NaN()).ok());
  auto unknown = apply_param({}, "nose", 0.5);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("'nose'"), std::string::npos);
}

// With a rig, the accepted range is what the rig draws: the renderer would
// clamp anything beyond, so `yaw=60` used to draw 45 without a word.
TEST(ApplyParam, WithARigTheRangeIsWhatItDraws) {
  auto rig = load_rig(std::string(TOONFACE_SOURCE_DIR) + "/models/rigs/kid.json");
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  EXPECT_TRUE(apply_param({}, "yaw", 45, &rig.value()).ok());
  auto yaw = apply_param({}, "yaw", 60, &rig.value());
  ASSERT_FALSE(yaw.ok());
  EXPECT_NE(yaw.error().message.find("'yaw': 60 is outside -45..45 degrees"), std::string::npos)
      << yaw.error().message;
  rig->max_yaw_deg = 30;  // the head's limit narrows the parameter's
  yaw = apply_param({}, "yaw", 40, &rig.value());
  ASSERT_FALSE(yaw.ok());
  EXPECT_NE(yaw.error().message.find("-30..30"), std::string::npos) << yaw.error().message;
  auto gaze = apply_param({}, "gaze_x", -1.5, &rig.value());
  ASSERT_FALSE(gaze.ok());
  EXPECT_NE(gaze.error().message.find("-1..1"), std::string::npos) << gaze.error().message;
  EXPECT_EQ(apply_param({}, "blush", 0.5, &rig.value()).value().extra.size(), 1u);
}

// One set of names: the rig file's short keys are not parameter names.
TEST(ApplyParam, RigFileKeysAreAnsweredWithTheParameterName) {
  for (const auto& [key, name] : {std::pair{"eye_open_l", "eye_open_left"},
                                  {"eye_open_r", "eye_open_right"},
                                  {"brow_l", "brow_left"},
                                  {"brow_r", "brow_right"}}) {
    auto r = apply_param({}, key, 0.5);
    ASSERT_FALSE(r.ok()) << key;
    EXPECT_NE(r.error().message.find(std::string("the parameter is ") + name), std::string::npos)
        << r.error().message;
  }
}

double triangles_area(const std::vector<Vec2>& pts, const std::vector<int>& idx) {
  double area = 0;
  for (std::size_t k = 0; k + 2 < idx.size(); k += 3) {
    const Vec2 tri[3] = {pts[idx[k]], pts[idx[k + 1]], pts[idx[k + 2]]};
    area += std::abs(signed_area2(tri)) / 2;
  }
  return area;
}

TEST(EarClip, CoversAConcavePolygonExactly) {
  // A "U": concave, clockwise.
  std::vector<Vec2> u = {{0, 0}, {0, 3}, {1, 3}, {1, 1}, {2, 1}, {2, 3}, {3, 3}, {3, 0}};
  const auto idx = triangulate_ear_clip(u);
  EXPECT_EQ(idx.size(), 3 * (u.size() - 2));
  EXPECT_NEAR(triangles_area(u, idx), std::abs(signed_area2(u)) / 2, 1e-9);
  EXPECT_NEAR(triangles_area(u, idx), 7.0, 1e-9);
}

TEST(MeshBuilder, StrokeCoversItsWidth) {
  MeshBuilder mesh(false);  // no antialiasing pad: area is exact
  const std::vector<Vec2> line = {{0, 0}, {10, 0}};
  mesh.stroke(line, false, 2.0, {1, 0, 0, 1});
  std::vector<Vec2> pts;
  for (const Vertex& v : mesh.vertices()) pts.push_back({v.x_px, v.y_px});
  std::vector<int> idx(pts.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  // 10 long plus square caps of 1 at each end, 2 wide.
  EXPECT_NEAR(triangles_area(pts, idx), 24.0, 1e-4);
}

}  // namespace
}  // namespace toonface::avatar
