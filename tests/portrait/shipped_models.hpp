// The shipped organ library and face statistics, loaded once per test
// binary (loading draws and measures every image variant).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "portrait/face_stats.hpp"
#include "portrait/organ_library.hpp"
#include "tests/support/data_dir.hpp"

namespace toonface::portrait {

inline std::string models(const std::string& name) {
  return (testing::source_dir() / "models" / "portrait" / name).string();
}

// A load failure fails the calling test and returns an empty library.
inline const OrganLibrary& library() {
  static const OrganLibrary lib = [] {
    auto loaded = load_organ_library(models("organs.json"));
    EXPECT_TRUE(loaded.ok()) << loaded.error().message;
    return loaded.ok() ? std::move(loaded.value()) : OrganLibrary{};
  }();
  return lib;
}

inline const FaceStats& stats() {
  static const FaceStats s = [] {
    auto loaded = load_face_stats(models("face_stats.json"));
    EXPECT_TRUE(loaded.ok()) << loaded.error().message;
    return loaded.ok() ? std::move(loaded.value()) : FaceStats{};
  }();
  return s;
}

}  // namespace toonface::portrait
