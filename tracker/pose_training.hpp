// Fits the geometric pose mapping (geometric_pose.hpp) on pose-labelled
// faces (GENKI-4K's crops and the CLM references of the shared clips) and
// writes it as a pose model file.
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/pose_model.hpp"
#include "tracker/pose_reference.hpp"

namespace toonface::tracker {

// Version 1's quadratic mapping, fitted by least squares of each
// view-relative reference angle on the ratios of `train` (degenerate ratios
// skipped). Requires at least 6 usable samples.
QuadraticPoseMapping fit_quadratic_pose_mapping(const std::vector<PoseSample>& train);

// The arctangent mapping: each eye-line ratio regressed on its angle (Ry
// on tan(yaw) cos(pitch) and tan(yaw) sin(pitch), Rp on tan(pitch), the eye
// line on roll) by least squares, so the noise of the ratio (face proportions, landmark jitter)
// does not pull the estimate toward the middle of the training range; inverting the lines gives an
// estimate whose slope against the reference is 1 on the training data. Requires at least 2 usable
// samples with distinct angles.
PoseMapping fit_pose_mapping(const std::vector<PoseSample>& train);

// Fits fit_pose_mapping on the samples that are not held out, reports
// (stderr) each source's correlation of the reference with the ratios (the
// sign check of docs/pose.md) and GENKI's held-out MAE and slope, and
// writes the model. Guarantees: on success `out_path` holds the model and
// the returned info is what was written to it. Errors name the file.
Result<PoseFitInfo> train_pose_model(const std::vector<PoseSample>& samples,
                                     const std::string& data_description,
                                     const std::string& out_path);

}  // namespace toonface::tracker
