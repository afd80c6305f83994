// The shipped kid (models/vdfes/kid) as far as the builder goes: its
// sketches, its base model, its closed components' fitted meshes and every
// feature curve,
// built once per test binary. A failure fails the calling test and leaves
// the parts not built empty.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "avatar/vdfes/build/base_model.hpp"
#include "avatar/vdfes/build/closed_surface.hpp"
#include "avatar/vdfes/build/feature_curves.hpp"
#include "avatar/vdfes/build/model_build.hpp"
#include "avatar/vdfes/build/sketch.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::testing::vdfes {

struct KidModel {
  toonface::vdfes::Sketches sketches;
  std::map<std::string, toonface::vdfes::Mesh> closed;  // fitted, by component
  std::map<std::string, toonface::vdfes::FeatureCurve> curves;
  toonface::vdfes::BaseModel base;  // every component's mesh
};

inline std::filesystem::path kid_folder() {
  return toonface::testing::source_dir() / "models" / "vdfes" / "kid";
}

inline const KidModel& kid_model() {
  static const KidModel kid = [] {
    KidModel k;
    auto sketches = toonface::vdfes::read_sketches(kid_folder().string());
    EXPECT_TRUE(sketches.ok()) << sketches.error().message;
    if (!sketches.ok()) return k;
    k.sketches = std::move(sketches).value();
    auto base = toonface::vdfes::build_base_model(k.sketches);
    EXPECT_TRUE(base.ok()) << base.error().message;
    if (!base.ok()) return k;
    k.base = std::move(base).value();
    for (const auto& c : k.sketches.character.components)
      if (c.type == toonface::vdfes::ComponentType::kClosed)
        k.closed[c.name] =
            k.base.components[static_cast<std::size_t>(k.base.index_of(c.name))].mesh;
    auto curves = toonface::vdfes::feature_curves(k.sketches, k.closed);
    EXPECT_TRUE(curves.ok()) << curves.error().message;
    if (curves.ok()) k.curves = std::move(curves).value();
    return k;
  }();
  return kid;
}

// The kid's premium model as `toonface vdfes build models/vdfes/kid` builds
// it (4 s), once per test binary; empty (no components) when it does not
// build, after failing the calling test.
inline const toonface::vdfes::Model& kid_built_model() {
  static const toonface::vdfes::Model model = [] {
    auto built = toonface::vdfes::build_model(kid_folder().string());
    EXPECT_TRUE(built.ok()) << built.error().message;
    return built.ok() ? std::move(built).value() : toonface::vdfes::Model{};
  }();
  return model;
}

inline std::filesystem::path shipped_model_path() {
  return toonface::testing::source_dir() / "models" / "rigs" / "premium_kid.vdfes";
}

}  // namespace toonface::testing::vdfes
