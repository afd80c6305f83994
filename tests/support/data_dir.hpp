// Where the tests find ../shared/data: $TOONFACE_DATA, else the folder
// beside the checkout. Tests that need it call require_data_dir(), which
// fails the test with a clear message when the data is missing.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace toonface::testing {

inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("TOONFACE_DATA"); env != nullptr && *env != '\0') return env;
  return TOONFACE_DEFAULT_DATA_DIR;
}

// Returns "" after recording a fatal failure when `relative` is missing.
inline std::string data_path(const std::string& relative) {
  const auto path = data_dir() / relative;
  if (!std::filesystem::exists(path)) {
    ADD_FAILURE() << "test data missing: " << path
                  << " (set TOONFACE_DATA to the shared/data folder)";
    return {};
  }
  return path.string();
}

#define TOONFACE_REQUIRE_DATA(var, relative)                        \
  const std::string var = ::toonface::testing::data_path(relative); \
  if (var.empty()) return

inline std::filesystem::path source_dir() {
  return TOONFACE_SOURCE_DIR;
}
inline std::filesystem::path binary_dir() {
  return TOONFACE_BINARY_DIR;
}

}  // namespace toonface::testing
