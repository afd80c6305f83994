// A closed component's base surface (avatar/vdfes/build/closed_surface.hpp):
// quarter-oval inflation and eq. (1)'s silhouette fitting, on analytic
// shapes and on the shipped kid's sketches.
#include "avatar/vdfes/build/closed_surface.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "avatar/vdfes/build/sketch.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::vdfes {
namespace {

std::vector<Point2> ellipse(double cx, double cy, double rx, double ry, int n = 256) {
  std::vector<Point2> out;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    out.push_back({cx + rx * std::cos(t), cy + ry * std::sin(t)});
  }
  return out;
}

int euler_characteristic(const Mesh& m) {
  std::set<std::pair<int, int>> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      edges.insert({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  return static_cast<int>(m.vertices.size()) - static_cast<int>(edges.size()) +
         static_cast<int>(m.triangles.size());
}

// Triangles whose normal points into a star-shaped solid about `centre`
// (a fold, or the wrong orientation).
int inward_triangles(const Mesh& m, const Eigen::Vector3d& centre) {
  int n = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3d& b = m.vertices[static_cast<std::size_t>(t[1])];
    const Eigen::Vector3d& c = m.vertices[static_cast<std::size_t>(t[2])];
    n += (b - a).cross(c - a).dot((a + b + c) / 3 - centre) <= 0;
  }
  return n;
}

TEST(QuarterOvals, AnEllipsoidsFrontAndSideSilhouettesInflateOntoTheEllipsoid) {
  // Radii 0.9 (x), 1.1 (y), 0.7 (z), centred at (0, 0.1, 0.2). Seen from the
  // side (longitude 90) depth shows as -x.
  const auto front = ellipse(0, 0.1, 0.9, 1.1);
  const auto side = ellipse(-0.2, 0.1, 0.7, 1.1);
  auto mesh = inflate_quarter_ovals(front, side, 20, 32);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  EXPECT_EQ(mesh->vertices.size(), 20u * 32 + 2);
  EXPECT_EQ(euler_characteristic(*mesh), 2);
  EXPECT_EQ(inward_triangles(*mesh, {0, 0.1, 0.2}), 0);
  double worst = 0;
  for (const auto& v : mesh->vertices) {
    const double r = std::hypot(v.x() / 0.9, (v.y() - 0.1) / 1.1, (v.z() - 0.2) / 0.7);
    worst = std::max(worst, std::abs(r - 1));
  }
  EXPECT_LT(worst, 2e-3);  // the loops are polygons of 256 points
  // Every ring is denser toward the poles: the first ring is nearer the
  // bottom pole than the rings are to each other in the middle.
  const double first_gap = mesh->vertices[1].y() - mesh->vertices[0].y();
  const double middle_gap = mesh->vertices[1 + 10 * 32].y() - mesh->vertices[1 + 9 * 32].y();
  EXPECT_LT(first_gap, middle_gap / 2);
}

TEST(QuarterOvals, FourHalfAxesFollowAnAsymmetricSilhouette) {
  // A front loop wider to the right than to the left of its middle at one
  // height: the ring follows both sides.
  std::vector<Point2> front;
  for (const Point2& p : ellipse(0, 0, 1, 1)) front.push_back({p.x > 0 ? p.x * 1.5 : p.x, p.y});
  auto mesh = inflate_quarter_ovals(front, ellipse(0, 0, 0.8, 1), 9, 16);
  ASSERT_TRUE(mesh.ok()) << mesh.error().message;
  double right = 0, left = 0;
  for (const auto& v : mesh->vertices) right = std::max(right, v.x()), left = std::min(left, v.x());
  EXPECT_NEAR(right, 1.5, 0.02);
  EXPECT_NEAR(left, -1.0, 0.02);
  // Halfway up, the right half-axis is shorter than the left (0.5 against
  // 0.75 about the middle 0.25), as the loop is there.
  const auto ring = [&](double y) {
    double r = -1e9, l = 1e9;
    for (const auto& v : mesh->vertices)
      if (std::abs(v.y() - y) < 1e-9) r = std::max(r, v.x()), l = std::min(l, v.x());
    return std::pair{r, l};
  };
  const double y_mid = mesh->vertices[1 + 7 * 16].y();  // a ring well above the middle
  const auto [r, l] = ring(y_mid);
  const double w = std::sqrt(1 - y_mid * y_mid);
  EXPECT_NEAR(r, 1.5 * w, 0.02);
  EXPECT_NEAR(l, -w, 0.02);
  EXPECT_EQ(euler_characteristic(*mesh), 2);
}

TEST(QuarterOvals, SilhouettesSharingNoHeightAreRefused) {
  auto mesh = inflate_quarter_ovals(ellipse(0, 0, 1, 1), ellipse(0, 5, 1, 1), 8, 16);
  ASSERT_FALSE(mesh.ok());
  EXPECT_NE(mesh.error().message.find("share no height"), std::string::npos);
}

TEST(SilhouetteIou, IsOneForTheShapeItselfAndFallsWithAnOffset) {
  const auto front = ellipse(0, 0, 1, 1.2);
  auto mesh = inflate_quarter_ovals(front, ellipse(0, 0, 0.8, 1.2), 24, 48);
  ASSERT_TRUE(mesh.ok());
  EXPECT_GT(silhouette_iou(*mesh, {{0, 0}, front}, 200), 0.99);
  // Shifted by a tenth of its width: IoU about 1 - 2 x 0.1 x 4/pi / 2.
  EXPECT_LT(silhouette_iou(*mesh, {{0, 0}, ellipse(0.2, 0, 1, 1.2)}, 200), 0.9);
}

// The shipped kid: the measure of issue 17 on its closed components.
TEST(KidBaseModel, SkullAndHairMatchEveryDrawnSilhouetteAndTheFitBeatsTheRoughMesh) {
  auto sketches = read_sketches((testing::source_dir() / "models" / "vdfes" / "kid").string());
  ASSERT_TRUE(sketches.ok()) << sketches.error().message;
  const CharacterTemplate& c = sketches->character;
  const double px = measure_px_per_unit(c);
  for (const char* name : {"skull", "hair"}) {
    const std::vector<DrawnSilhouette> drawn = neutral_silhouettes(*sketches, name);
    ASSERT_EQ(drawn.size(), 15u) << name;  // 9 drawn, 6 mirrored
    auto built = build_closed_component(*sketches, name);
    ASSERT_TRUE(built.ok()) << built.error().message;
    const Mesh* rough = &built->rough;
    const Mesh& fitted = built->fitted;
    const FitReport& report = built->report;
    EXPECT_EQ(report.iterations, c.find(name)->solver.iterations);
    for (int pulled : report.constrained) EXPECT_GT(pulled, 100) << name;
    double rough_sum = 0, fitted_sum = 0;
    for (const DrawnSilhouette& d : drawn) {
      const double r = silhouette_iou(*rough, d, px), f = silhouette_iou(fitted, d, px);
      const bool key = d.view == View{0, 0} || d.view == View{0, 90};
      EXPECT_GE(f, key ? 0.97 : 0.93)
          << name << " at lat " << d.view.latitude_deg << " lon " << d.view.longitude_deg;
      rough_sum += r;
      fitted_sum += f;
    }
    EXPECT_GT(fitted_sum, rough_sum) << name << ": eq. (1) does not improve on the inflation";
    EXPECT_EQ(euler_characteristic(fitted), 2);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& v : fitted.vertices) centre += v / static_cast<double>(fitted.vertices.size());
    EXPECT_EQ(inward_triangles(fitted, centre), 0) << name << ": folded triangles";
    EXPECT_EQ(inward_triangles(*rough, centre), 0) << name << ": folded rough triangles";
  }
}

}  // namespace
}  // namespace toonface::vdfes
