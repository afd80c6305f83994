// The base model (avatar/vdfes/build/base_model.hpp) and the extrusion it
// builds the nose with (extrude.hpp), on an analytic nose and on the kid.
#include "avatar/vdfes/build/base_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <set>

#include "avatar/vdfes/build/extrude.hpp"
#include "avatar/vdfes/build/patch.hpp"
#include "tests/vdfes/kid_model.hpp"

namespace toonface::vdfes {
namespace {

std::vector<Point2> circle(double r, int n = 256) {
  std::vector<Point2> out;
  for (int i = 0; i < n; ++i)
    out.push_back(
        {r * std::cos(2 * std::numbers::pi * i / n), r * std::sin(2 * std::numbers::pi * i / n)});
  return out;
}

double sphere_z(double x, double y) {
  return std::sqrt(std::max(0.0, 1 - x * x - y * y));
}

// A unit sphere, a round base of radius 0.15 on its front and a profile
// standing 0.2 out of it at the middle.
struct AnalyticNose {
  Mesh sphere = inflate_quarter_ovals(circle(1), circle(1), 48, 96).value();
  std::vector<Eigen::Vector3d> base, profile;
  AnalyticNose() {
    for (int i = 0; i < 32; ++i) {
      const double t = 2 * std::numbers::pi * i / 32;
      const double x = 0.15 * std::cos(t), y = 0.15 * std::sin(t);
      base.emplace_back(x, y, sphere_z(x, y));
    }
    for (int i = 0; i <= 40; ++i) {  // top to bottom, a half sine
      const double y = 0.15 - 0.3 * i / 40;
      profile.emplace_back(0, y, sphere_z(0, y) + 0.2 * std::sin(std::numbers::pi * i / 40));
    }
  }
  // The profile's depth at height y (linear between its points).
  double profile_z(double y) const {
    for (std::size_t i = 0; i + 1 < profile.size(); ++i)
      if (y <= profile[i].y() && y >= profile[i + 1].y()) {
        const double t = (profile[i].y() - y) / (profile[i].y() - profile[i + 1].y());
        return profile[i].z() + t * (profile[i + 1].z() - profile[i].z());
      }
    return NAN;
  }
};

TEST(Extrusion, RisesFromItsBaseAlongItsProfile) {
  const AnalyticNose n;
  auto nose = extrude_from_profile(n.base, n.profile, n.sphere);
  ASSERT_TRUE(nose.ok()) << nose.error().message;
  const auto loops = boundary_loops(*nose);
  ASSERT_EQ(loops.size(), 1u);
  const std::set<int> boundary(loops[0].begin(), loops[0].end());
  // The boundary on the base ring (on the sphere, radius 0.15 about the axis).
  for (int v : loops[0]) {
    const auto& p = nose->vertices[static_cast<std::size_t>(v)];
    EXPECT_NEAR(std::hypot(p.x(), p.y()), 0.15, 2e-3);
    EXPECT_NEAR(p.norm(), 1.0, 2e-3);
  }
  // The mid-line on the profile; the rest between the sphere and the profile.
  int mid = 0;
  for (std::size_t i = 0; i < nose->vertices.size(); ++i) {
    const auto& p = nose->vertices[i];
    if (boundary.contains(static_cast<int>(i))) continue;
    EXPECT_GE(p.z(), sphere_z(p.x(), p.y()) - 1e-3);
    EXPECT_LE(p.z(), n.profile_z(p.y()) + 1e-3);
    if (std::abs(p.x()) < 1e-12) {
      EXPECT_NEAR(p.z(), n.profile_z(p.y()), 5e-3) << p.y();
      ++mid;
    }
  }
  EXPECT_EQ(mid, 16 - 2);                  // one per row but the ring's top and bottom
  for (const auto& t : nose->triangles) {  // toward the viewer
    const Eigen::Vector3d normal = (nose->vertices[static_cast<std::size_t>(t[1])] -
                                    nose->vertices[static_cast<std::size_t>(t[0])])
                                       .cross(nose->vertices[static_cast<std::size_t>(t[2])] -
                                              nose->vertices[static_cast<std::size_t>(t[0])]);
    EXPECT_GT(normal.z(), 0);
  }
  EXPECT_GT(smallest_angle_deg(*nose), 3.0);
}

TEST(Extrusion, ABaseOffItsParentOrAFlatProfileIsRefused) {
  AnalyticNose n;
  auto off = n.base;
  for (auto& p : off) p.x() += 3;
  auto refused = extrude_from_profile(off, n.profile, n.sphere);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("not on its parent"), std::string::npos);
  auto flat = n.profile;
  for (auto& p : flat) p.y() = 0;
  refused = extrude_from_profile(n.base, flat, n.sphere);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("no height"), std::string::npos);
}

TEST(KidBaseModel, EveryComponentIsBuiltAndHangsOnItsParent) {
  const auto& kid = testing::vdfes::kid_model();
  ASSERT_EQ(kid.base.components.size(), kid.sketches.character.components.size());
  for (const ComponentMesh& cm : kid.base.components) {
    const Component* c = kid.sketches.character.find(cm.name);
    ASSERT_NE(c, nullptr);
    if (c->type == ComponentType::kClosed) {
      EXPECT_TRUE(boundary_loops(cm.mesh).empty()) << cm.name;
    } else {
      EXPECT_EQ(boundary_loops(cm.mesh).size(), 1u) << cm.name;
      EXPECT_GE(cm.boundary.size(), 16u) << cm.name;
    }
    EXPECT_EQ(cm.parent, c->parent.empty() ? -1 : kid.base.index_of(c->parent)) << cm.name;
    EXPECT_EQ(cm.attachment.size(), c->parent.empty() ? 0u : cm.mesh.vertices.size()) << cm.name;
    // A decal lies on its parent: its offset out (0.01, a lid over its
    // pupil 0.02), within the meshes' facets (the fringe hangs below the
    // hair's cut: docs/vdfes.md).
    if (c->depth == DepthRule::kSurface && cm.name != "fringe") {
      for (const Attachment& a : cm.attachment) EXPECT_LT(a.gap, 0.03) << cm.name;
    }
  }
  // The nose's base ring on the skull.
  const ComponentMesh& nose =
      kid.base.components[static_cast<std::size_t>(kid.base.index_of("nose"))];
  for (int v : nose.boundary) EXPECT_LT(nose.attachment[static_cast<std::size_t>(v)].gap, 2e-3);
  // A mirrored component is its partner's mesh mirrored, vertex for vertex.
  const ComponentMesh& left =
      kid.base.components[static_cast<std::size_t>(kid.base.index_of("ear_l"))];
  const ComponentMesh& right =
      kid.base.components[static_cast<std::size_t>(kid.base.index_of("ear_r"))];
  ASSERT_EQ(left.mesh.vertices.size(), right.mesh.vertices.size());
  for (std::size_t i = 0; i < left.mesh.vertices.size(); ++i) {
    EXPECT_DOUBLE_EQ(left.mesh.vertices[i].x(), -right.mesh.vertices[i].x());
    EXPECT_DOUBLE_EQ(left.mesh.vertices[i].y(), right.mesh.vertices[i].y());
  }
}

}  // namespace
}  // namespace toonface::vdfes
