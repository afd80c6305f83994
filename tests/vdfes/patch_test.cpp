// A patch inside its 3D boundary (avatar/vdfes/build/patch.hpp), on
// analytic loops and on every patch of the shipped kid.
#include "avatar/vdfes/build/patch.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <set>

#include "avatar/vdfes/build/feature_curves.hpp"
#include "tests/support/data_dir.hpp"
#include "tests/vdfes/kid_model.hpp"

namespace toonface::vdfes {
namespace {

std::vector<Eigen::Vector3d> loop_of(int n, double rx, double ry, double z, double crescent = 0) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * std::numbers::pi * i / n;
    double y = ry * std::sin(t);
    if (crescent > 0 && y < 0) y *= -crescent;  // the lower edge bent up: a crescent
    out.emplace_back(rx * std::cos(t), y, z);
  }
  return out;
}

int euler(const Mesh& m) {
  std::set<std::pair<int, int>> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      edges.insert(
          {std::min(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)]),
           std::max(t[static_cast<std::size_t>(k)], t[static_cast<std::size_t>((k + 1) % 3)])});
  return static_cast<int>(m.vertices.size() - edges.size() + m.triangles.size());
}

TEST(Patch, AnEllipsesPatchIsOneDiscWithItsBoundaryOnTheLoopFacingOut) {
  const auto loop = loop_of(64, 0.3, 0.2, 0.8);
  auto patch = patch_inside(loop, {});
  ASSERT_TRUE(patch.ok()) << patch.error().message;
  EXPECT_EQ(euler(*patch), 1);
  const auto loops = boundary_loops(*patch);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 20u * 4);  // 20 edges of <= 0.08, doubled by each level
  for (int v : loops[0]) {
    const auto& p = patch->vertices[static_cast<std::size_t>(v)];
    EXPECT_NEAR(std::hypot(p.x() / 0.3, p.y() / 0.2), 1.0, 0.01);
    EXPECT_NEAR(p.z(), 0.8, 1e-9);
  }
  for (const auto& t : patch->triangles) {  // all facing +z, out of the head
    const Eigen::Vector3d n = (patch->vertices[static_cast<std::size_t>(t[1])] -
                               patch->vertices[static_cast<std::size_t>(t[0])])
                                  .cross(patch->vertices[static_cast<std::size_t>(t[2])] -
                                         patch->vertices[static_cast<std::size_t>(t[0])]);
    EXPECT_GT(n.z(), 0);
  }
  EXPECT_GT(smallest_angle_deg(*patch), 18.0);  // refined, smoothed
}

TEST(Patch, ACrescentIsTriangulatedWithoutItsCentreAndADecalLiesOnItsParent) {
  auto brow = patch_inside(loop_of(64, 0.3, 0.1, 0.9, 0.6), {});
  ASSERT_TRUE(brow.ok()) << brow.error().message;
  EXPECT_EQ(euler(*brow), 1);
  EXPECT_EQ(boundary_loops(*brow).size(), 1u);
  // On a sphere of radius 1: every interior vertex at the sphere's depth + 0.01.
  const DepthOnParent sphere = [](double x, double y) -> std::optional<double> {
    const double r2 = 1 - x * x - y * y;
    if (r2 < 0) return std::nullopt;
    return std::sqrt(r2) + 0.01;
  };
  auto eye = patch_inside(loop_of(48, 0.2, 0.15, 0.99), {}, sphere);
  ASSERT_TRUE(eye.ok());
  const auto loops = boundary_loops(*eye);
  ASSERT_EQ(loops.size(), 1u);
  const std::set<int> boundary(loops[0].begin(), loops[0].end());
  int interior = 0;
  for (std::size_t i = 0; i < eye->vertices.size(); ++i) {
    if (boundary.contains(static_cast<int>(i))) continue;
    const auto& p = eye->vertices[i];
    EXPECT_NEAR(p.z(), *sphere(p.x(), p.y()), 1e-12);
    ++interior;
  }
  EXPECT_GT(interior, 10);
}

TEST(Patch, ALoopWithoutAreaIsRefused) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 8; ++i) line.emplace_back(i * 0.1, 0, 0.5);
  auto patch = patch_inside(line, {});
  ASSERT_FALSE(patch.ok());
  EXPECT_NE(patch.error().message.find("no area"), std::string::npos);
}

// Every patch of the shipped kid, on its 3D boundary.
TEST(KidPatches, EveryPatchIsADiscOnItsBoundary) {
  const auto& kid = testing::vdfes::kid_model();
  ASSERT_FALSE(kid.curves.empty());
  const auto* curves = &kid.curves;
  int patches = 0;
  for (const auto& [name, curve] : *curves) {
    if (!curve.closed || name.ends_with(".base")) continue;  // the nose is extruded
    auto patch = patch_inside(curve.points, {});
    ASSERT_TRUE(patch.ok()) << name << ": " << patch.error().message;
    EXPECT_EQ(euler(*patch), 1) << name;
    EXPECT_EQ(boundary_loops(*patch).size(), 1u) << name;
    // Interior points where triangles were thin, tangential smoothing after
    // the butterfly, slivers collapsed: the eyes, pupils, ears and the mouth
    // keep every angle above 18 deg (before the interior points: the mouth
    // 3.8). A crescent's tips (brows, lids) are as sharp as drawn (a lid's
    // 3.7 deg): the thin triangles stay there (5% of a lid below 10 deg,
    // 0.3% of a brow).
    const bool round =
        !name.starts_with("brow") && !name.starts_with("lid") && !name.starts_with("fringe");
    const double smallest = smallest_angle_deg(*patch), thin = thin_share(*patch, 10);
    if (round) {
      EXPECT_GT(smallest, 18.0) << name;
    }
    EXPECT_LT(thin, name.starts_with("lid") ? 0.06 : 0.01) << name;
    EXPECT_GT(smallest, name.starts_with("lid") ? 3.0 : 4.0) << name;
    std::printf(
        "[ figures  ] %s: %zu vertices, %zu triangles, smallest angle %.1f deg, %.1f%% below 10\n",
        name.c_str(), patch->vertices.size(), patch->triangles.size(), smallest, 100 * thin);
    ++patches;
  }
  EXPECT_EQ(patches, 12);  // eyes, pupils, lids, brows, ears, mouth, fringe
}

}  // namespace
}  // namespace toonface::vdfes
