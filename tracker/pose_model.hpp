// The pose mapping's file format: a small versioned JSON document
// ("format": "toonface-pose-geometric", "version": 2: the arctangent
// mapping of geometric_pose.hpp; version 1 held the quadratic one), see
// docs/pose.md.
#pragma once

#include <string>
#include <string_view>

#include "common/result.hpp"
#include "tracker/geometric_pose.hpp"

namespace toonface::tracker {

inline constexpr const char* kPoseModelFormat = "toonface-pose-geometric";
inline constexpr int kPoseModelVersion = 2;

// How a mapping was fitted, stored beside the coefficients for the reader.
struct PoseFitInfo {
  std::string data_description;
  int train_count = 0;
  int held_out_count = 0;
  double held_out_mae_yaw_deg = 0;
  double held_out_mae_pitch_deg = 0;
  double held_out_mae_roll_deg = 0;
  // Least-squares slope of the estimate on GENKI's held-out label.
  double held_out_slope_yaw = 0;
  double held_out_slope_pitch = 0;
  double held_out_slope_roll = 0;
};

struct PoseModel {
  PoseMapping mapping;
  PoseFitInfo fit;
};

// Errors name the file and the problem: unreadable, not JSON, wrong format,
// wrong version, missing or mistyped keys, a zero slope (a mapping that
// cannot be inverted).
Result<PoseModel> load_pose_model(const std::string& path);
// The same from the file's text (fuzz/); `path` names it in errors.
Result<PoseModel> parse_pose_model_text(std::string_view text, const std::string& path);

// Writes (replacing) `path`. Errors name the file.
Status save_pose_model(const std::string& path, const PoseModel& model);

}  // namespace toonface::tracker
