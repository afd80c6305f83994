// The tracker's models, loaded once and never changed after: the still-image
// finder and the video track share one set.
#pragma once

#include <memory>
#include <optional>

#include "common/result.hpp"
#include "tracker/expression_estimator.hpp"
#include "tracker/face_tracker.hpp"
#include "tracker/geometric_pose.hpp"
#include "tracker/landmark_fitter.hpp"
#include "tracker/pnp_pose.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::tracker {

struct TrackerModels {
  LandmarkFitter fitter;
  PoseMapping pose_mapping;  // fitted (models/pose_geometric.json) or the built-in one
  std::optional<PointDistributionModel> pdm;
  std::optional<FaceModel3d> face3d;
  // Every user copies it: a copy shares the SVMs and starts with its own,
  // uncalibrated user state (tracker/expression_estimator.hpp).
  std::optional<ExpressionEstimator> expression;
};

// Loads the files `settings` names (an empty path leaves that model out; see
// TrackerSettings). Errors name the model file and the problem.
Result<std::shared_ptr<const TrackerModels>> load_tracker_models(const TrackerSettings& settings);

}  // namespace toonface::tracker
