// Key deformations of the shipped kid (avatar/vdfes/build/key_deformation.hpp):
// at every key view, drawn or mirrored, the model reproduces the drawn
// strokes (design 6: mean <= 1 px, p95 <= 2 px, max <= 4 px at 480 px frame
// height), the styled strokes at most half as far as the undeformed base
// model, and no triangle folds.
#include "avatar/vdfes/build/key_deformation.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "avatar/vdfes/build/model_build.hpp"
#include "tests/vdfes/kid_model.hpp"

namespace toonface::vdfes {
namespace {

// The strokes models/vdfes/author_kid.py draws other than the model shows
// them (its `styled`), at longitude 45 and 90 and mirrored.
bool styled(const View& v, const std::string& label) {
  static const std::set<std::string> at45 = {"eye_l.outline", "pupil_l.outline", "lid_l.outline",
                                             "nose.base"};
  static const std::set<std::string> at_minus45 = {"eye_r.outline", "pupil_r.outline",
                                                   "lid_r.outline", "nose.base"};
  if (v.longitude_deg == 45) return at45.contains(label);
  if (v.longitude_deg == -45) return at_minus45.contains(label);
  if (v.longitude_deg == 90) return label == "ear_r.outline";
  if (v.longitude_deg == -90) return label == "ear_l.outline";
  return false;
}

TEST(KidKeys, EveryKeyViewReproducesItsStrokesWithoutFolds) {
  const auto& kid = testing::vdfes::kid_model();
  ASSERT_FALSE(kid.base.components.empty());
  const double px = measure_px_per_unit(kid.sketches.character);
  const SketchSet& neutral = kid.sketches.sets.front();
  int views = 0, styled_strokes = 0;
  const auto keys = key_poses(kid.base, kid.sketches);  // as the model holds them
  ASSERT_TRUE(keys.ok()) << keys.error().message;
  ASSERT_EQ(keys->size(), 15u);  // 9 drawn, 6 mirrored
  for (const KeyPose& pose : *keys) {
    const View view = pose.view;
    const double lat = view.latitude_deg, lon = view.longitude_deg;
    const auto strokes = strokes_at(kid.sketches, neutral, view);
    ASSERT_FALSE(strokes.empty()) << lat << " " << lon;
    const auto before = reproduction(kid.base, undeformed(kid.base, view), strokes, px);
    const auto after = reproduction(kid.base, pose, strokes, px);
    ASSERT_EQ(after.size(), strokes.size());
    ASSERT_EQ(before.size(), strokes.size());
    for (std::size_t i = 0; i < after.size(); ++i) {
      const auto& a = after[i];
      const std::string where =
          "lat " + std::to_string(lat) + " lon " + std::to_string(lon) + " " + a.label;
      EXPECT_LE(a.mean_px, 1.0) << where;
      EXPECT_LE(a.p95_px, 2.0) << where;
      EXPECT_LE(a.max_px, 4.0) << where;
      if (styled(view, a.label)) {
        EXPECT_LE(a.mean_px, 0.5 * before[i].mean_px) << where;
        EXPECT_LE(a.max_px, 0.5 * before[i].max_px) << where;
        ++styled_strokes;
        std::printf("[ figures  ] styled %s: base %.2f/%.2f/%.2f px, key %.2f/%.2f/%.2f px\n",
                    where.c_str(), before[i].mean_px, before[i].p95_px, before[i].max_px, a.mean_px,
                    a.p95_px, a.max_px);
      }
    }
    EXPECT_EQ(folded_triangles(kid.base, pose), 0) << lat << " " << lon;
    ++views;
  }
  EXPECT_EQ(views, 15);  // 9 drawn, 6 mirrored
  EXPECT_EQ(styled_strokes, 3 * (4 + 4) + 3 * 2);
}

TEST(KidKeys, AComponentNotDrawnFollowsItsParent) {
  const auto& kid = testing::vdfes::kid_model();
  ASSERT_FALSE(kid.base.components.empty());
  // At the side the left eye is hidden: not drawn, so carried by the skull.
  const View side{0, 90};
  const auto strokes = strokes_at(kid.sketches, kid.sketches.sets.front(), side);
  const KeyPose pose = key_deformation(kid.base, kid.sketches, strokes, side);
  const int eye = kid.base.index_of("eye_l"), skull = kid.base.index_of("skull");
  ASSERT_GE(eye, 0);
  EXPECT_FALSE(pose.fitted[static_cast<std::size_t>(eye)]);
  EXPECT_TRUE(pose.fitted[static_cast<std::size_t>(skull)]);
  const auto& cm = kid.base.components[static_cast<std::size_t>(eye)];
  for (std::size_t i = 0; i < cm.mesh.vertices.size(); ++i) {
    const Eigen::Vector3d expected =
        cm.mesh.vertices[i] + carried(cm.attachment[i],
                                      kid.base.components[static_cast<std::size_t>(skull)].mesh,
                                      pose.vertices[static_cast<std::size_t>(skull)]);
    EXPECT_LT((pose.vertices[static_cast<std::size_t>(eye)][i] - expected).norm(), 1e-12);
  }
  // And it hangs on the skull: every vertex within 0.02 head units of it.
  for (const auto& a : cm.attachment) EXPECT_LT(a.gap, 0.02);
}

TEST(KidKeys, AMirroredViewIsTheMirrorOfTheDrawnOne) {
  const auto& kid = testing::vdfes::kid_model();
  const SketchSet& neutral = kid.sketches.sets.front();
  const auto drawn = strokes_at(kid.sketches, neutral, {0, 45});
  const auto mirrored = strokes_at(kid.sketches, neutral, {0, -45});
  ASSERT_EQ(drawn.size(), mirrored.size());
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    const Component* c = kid.sketches.character.find(drawn[i].component);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(mirrored[i].component, c->mirror.empty() ? c->name : c->mirror);
    ASSERT_EQ(mirrored[i].points.size(), drawn[i].points.size());
    EXPECT_DOUBLE_EQ(mirrored[i].points.front().x, -drawn[i].points.back().x);
  }
  EXPECT_TRUE(strokes_at(kid.sketches, neutral, {0, -30}).empty());  // not a key view
}

}  // namespace
}  // namespace toonface::vdfes
