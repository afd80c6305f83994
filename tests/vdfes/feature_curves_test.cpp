// Feature boundaries in 3D (avatar/vdfes/build/feature_curves.hpp): lifted
// onto an analytic surface, and the shipped kid's against its 3D truth.
#include "avatar/vdfes/build/feature_curves.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "avatar/vdfes/build/truth.hpp"
#include "tests/support/data_dir.hpp"
#include "tests/vdfes/kid_model.hpp"

namespace toonface::vdfes {
namespace {

std::vector<Point2> circle(double cx, double cy, double r, int n = 64) {
  std::vector<Point2> out;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    out.push_back({cx + r * std::cos(t), cy + r * std::sin(t)});
  }
  return out;
}

// An ellipsoid of radii 1, 1.2, 0.8 about the origin.
Mesh ellipsoid() {
  std::vector<Point2> front, side;
  for (const Point2& p : circle(0, 0, 1, 256)) front.push_back({p.x, 1.2 * p.y});
  for (const Point2& p : circle(0, 0, 1, 256)) side.push_back({0.8 * p.x, 1.2 * p.y});
  auto m = inflate_quarter_ovals(front, side, 40, 64);
  EXPECT_TRUE(m.ok());
  return m.ok() ? *m : Mesh{};
}

double ellipsoid_z(double x, double y) {
  return 0.8 * std::sqrt(std::max(0.0, 1 - x * x - (y / 1.2) * (y / 1.2)));
}

TEST(FeatureCurves, ACurveLiesOnItsParentsFrontSurfacePlusItsOffset) {
  const Mesh m = ellipsoid();
  EXPECT_NEAR(*front_depth(m, {0, 0}), 0.8, 0.005);
  EXPECT_FALSE(front_depth(m, {1.1, 0}).has_value());
  auto eye = lift_onto_surface(circle(0.35, 0.1, 0.12), m, 0.01);
  ASSERT_TRUE(eye.ok()) << eye.error().message;
  double worst = 0;
  for (const auto& p : *eye)
    worst = std::max(worst, std::abs(p.z() - 0.01 - ellipsoid_z(p.x(), p.y())));
  EXPECT_LT(worst, 0.01);
  // A loop hanging below the surface's edge (a fringe below the hair): the
  // points off it take the edge's depth straight above them.
  const Mesh cap = [] {
    Mesh c = ellipsoid();
    std::vector<std::array<int, 3>> kept;
    for (const auto& t : c.triangles)
      if (c.vertices[static_cast<std::size_t>(t[0])].y() > 0.5 &&
          c.vertices[static_cast<std::size_t>(t[1])].y() > 0.5 &&
          c.vertices[static_cast<std::size_t>(t[2])].y() > 0.5)
        kept.push_back(t);
    c.triangles = kept;
    return c;
  }();
  auto fringe = lift_onto_surface({{-0.2, 0.8}, {0.2, 0.8}, {0.2, 0.3}, {-0.2, 0.3}}, cap, 0);
  ASSERT_TRUE(fringe.ok()) << fringe.error().message;
  // The cap's lowest ring is between y = 0.5 and 0.62: the depth there.
  EXPECT_GT((*fringe)[2].z(), ellipsoid_z(0.2, 0.62) - 0.01);
  EXPECT_LT((*fringe)[2].z(), ellipsoid_z(0.2, 0.5) + 0.01);
  EXPECT_GT((*fringe)[2].z(), (*fringe)[1].z());  // lower on the ellipsoid is nearer
  auto outside = lift_onto_surface(circle(3, 0, 0.1), m, 0);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.error().message.find("wholly outside"), std::string::npos);
}

TEST(FeatureCurves, MirroredKeepsTheWindingAndErrorsMeasureInPixels) {
  const std::vector<Eigen::Vector3d> c{{1, 0, 0}, {2, 0, 0}, {2, 1, 0.5}};
  const auto m = mirrored(c);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0], Eigen::Vector3d(-2, 1, 0.5));
  EXPECT_EQ(m[2], Eigen::Vector3d(-1, 0, 0));
  const CurveError e = curve_error({{1.5, 0.1, 0}}, c, false, 100);
  EXPECT_NEAR(e.mean_px, 10, 1e-9);
  EXPECT_NEAR(e.max_px, 10, 1e-9);
}

// The shipped kid: each decal's boundary in 3D against the script's truth.
TEST(KidFeatureCurves, EveryDecalsBoundaryIsNearItsTruth) {
  const auto& kid = testing::vdfes::kid_model();
  ASSERT_FALSE(kid.curves.empty());
  const auto folder = testing::vdfes::kid_folder();
  const double px = measure_px_per_unit(kid.sketches.character);
  const auto* curves = &kid.curves;
  auto truth = read_truth((folder / "truth.json").string(), "neutral", {0, 0});
  ASSERT_TRUE(truth.ok()) << truth.error().message;
  // Every component but the closed ones, by stroke: 10 decal loops, two
  // ears, the nose's base and profile.
  EXPECT_EQ(curves->size(), 14u);
  for (const auto& [name, curve] : *curves) {
    const auto t = truth->find(name);
    if (name == "nose.profile") {  // drawn at the side only: no front-view truth
      EXPECT_EQ(t, truth->end());
      EXPECT_FALSE(curve.closed);
      continue;
    }
    ASSERT_NE(t, truth->end()) << name;
    const CurveError e = curve_error(t->second, curve.points, curve.closed, px);
    std::printf("[ figures  ] %s: mean %.2f px, max %.2f px from its truth\n", name.c_str(),
                e.mean_px, e.max_px);
    // On the skull itself (eyes, pupils, mouth, the nose's base) within a
    // pixel; the brows and lids lie 1-2 px off, the script's lift
    // differing from the builder's 0.01 per level; the fringe hangs off the
    // hair; the ears are as wide as the side view's styling draws them.
    const bool on_skull = name.starts_with("eye") || name.starts_with("pupil") ||
                          name == "mouth.outline" || name == "nose.base";
    const bool ear = name.starts_with("ear");
    // A decal follows its surface smoothly: its 3D length is near its
    // drawing's (a depth that jumped between the front and the back of the
    // hair made the fringe's 4.9 times as long).
    if (!ear) {
      double length3 = 0, length2 = 0;
      for (std::size_t i = 0; i < curve.points.size(); ++i) {
        const auto& a = curve.points[i];
        const auto& b = curve.points[(i + 1) % curve.points.size()];
        length3 += (b - a).norm();
        length2 += std::hypot(b.x() - a.x(), b.y() - a.y());
      }
      EXPECT_LT(length3, 1.3 * length2) << name;
    }
    EXPECT_LE(e.mean_px, on_skull ? 1.0 : ear ? 8.0 : 5.0) << name;
    EXPECT_LE(e.max_px, on_skull ? 1.5 : ear ? 12.0 : 10.0) << name;
  }
  auto missing = read_truth((folder / "truth.json").string(), "neutral", {0, 45.5});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("missing 'lat=0 lon=45.5'"), std::string::npos)
      << missing.error().message;
}

}  // namespace
}  // namespace toonface::vdfes
