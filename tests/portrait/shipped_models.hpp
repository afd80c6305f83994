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

// `load(path)`'s value, loaded once; a load failure fails the calling test
// and gives an empty value.
template <typename T, typename Load>
const T& loaded_once(const std::string& name, Load load) {
  static const T value = [&] {
    auto loaded = load(models(name));
    EXPECT_TRUE(loaded.ok()) << loaded.error().message;
    return loaded.ok() ? std::move(loaded.value()) : T{};
  }();
  return value;
}

inline const OrganLibrary& library() {
  return loaded_once<OrganLibrary>("organs.json", load_organ_library);
}

inline const FaceStats& stats() {
  return loaded_once<FaceStats>("face_stats.json", load_face_stats);
}

}  // namespace toonface::portrait
