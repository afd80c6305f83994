// One tracker shared by the tests of this executable: loading the 95 MB
// shape model takes about a second.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "tests/support/data_dir.hpp"
#include "tracker/face_tracker.hpp"

namespace toonface::testing {

inline std::string pose_model_path() {
  return (source_dir() / "models" / "pose_geometric.json").string();
}

struct TrackerOptions {
  bool smoothing = true;  // false: the One Euro filters off
  int neutral_pose_frames = 0;
};

// A fresh tracker (track() keeps state between frames).
inline std::unique_ptr<tracker::FaceTracker> make_tracker(TrackerOptions options = {}) {
  tracker::TrackerSettings settings;
  if (!options.smoothing) settings.rigid_filter.min_cutoff_hz = 0;
  settings.neutral_pose_frames = options.neutral_pose_frames;
  settings.pose_model_path = pose_model_path();
  settings.pdm_path = (source_dir() / "models" / "pdm_68.json").string();
  settings.face3d_path = (source_dir() / "models" / "face3d_68.json").string();
  settings.box_mapping_path = (source_dir() / "models" / "box_mapping.json").string();
  auto created = tracker::FaceTracker::create(settings);
  EXPECT_TRUE(created.ok()) << (created.ok() ? "" : created.error().message);
  return created.ok() ? std::move(created).value() : nullptr;
}

// For find_faces(), which keeps no state.
inline tracker::FaceTracker& still_tracker() {
  static std::unique_ptr<tracker::FaceTracker> shared = make_tracker();
  TOONFACE_CHECK(shared != nullptr, "tracker creation failed");
  return *shared;
}

}  // namespace toonface::testing
