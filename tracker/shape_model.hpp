// The point distribution model (PDM, Cootes et al. 1995): a mean 68-point
// shape and its principal modes of variation after generalised Procrustes
// alignment, trained from 300-W annotations. The tracker uses it to clamp
// implausible shapes, to tell a lost track from a face, and to smooth in its
// parameter space (similarity pose apart from the non-rigid modes).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

inline constexpr const char* kPdmFormat = "toonface-pdm";
inline constexpr int kPdmVersion = 1;
inline constexpr int kShapeDims = 2 * kLandmarkCount;  // x0, y0, x1, y1, ...

using ShapeVector = std::array<double, kShapeDims>;

// The similarity that takes model coordinates to image pixels:
// p_px = scale * R(rotation_rad) * q + (tx_px, ty_px).
struct SimilarityPose {
  double scale = 1;
  double rotation_rad = 0;
  double tx_px = 0;
  double ty_px = 0;
};

struct ShapeParams {
  SimilarityPose rigid;
  std::vector<double> modes;  // b, one per model mode
  ShapeVector residual{};     // what the modes miss, in model coordinates
};

struct PointDistributionModel {
  // Centroid at the origin, RMS distance of the points from it = 1.
  ShapeVector mean{};
  std::vector<ShapeVector> modes;  // orthonormal, strongest first
  std::vector<double> variances;   // eigenvalue of each mode (model units^2)
  // The 99th percentile of the training shapes' residual RMS after
  // projection: a fit-quality yardstick.
  double residual_rms_p99 = 0;
  // The 99th percentile of the training shapes' squared Mahalanobis distance.
  double mahalanobis2_p99 = 0;
  std::string data_description;
  int train_count = 0;
};

// Generalised Procrustes + PCA. Requires shapes.size() >= 10. Keeps the
// fewest modes that explain `variance_kept` of the variance, at most
// `max_modes`. mirror: also train on each shape mirrored (iBUG symmetry),
// which makes the model left-right symmetric.
struct PdmTrainingOptions {
  double variance_kept = 0.98;
  int max_modes = 30;
  bool mirror = true;
};
Result<PointDistributionModel> train_pdm(const std::vector<Landmarks>& shapes,
                                         const std::string& data_description,
                                         const PdmTrainingOptions& options = {});

// Alternates similarity alignment and mode projection (3 rounds). Guarantees:
// reconstruct(model, project(model, l)) == l up to float rounding (the
// residual carries what the modes miss).
ShapeParams project(const PointDistributionModel& model, const Landmarks& landmarks);
Landmarks reconstruct(const PointDistributionModel& model, const ShapeParams& params);

// sum b_i^2 / variance_i.
double mahalanobis2(const PointDistributionModel& model, const std::vector<double>& modes);
// RMS of the residual in model units (the shape's RMS radius is ~1).
double residual_rms(const ShapeParams& params);
// Each mode limited to +-n_sigma standard deviations.
std::vector<double> clamp_modes(const PointDistributionModel& model, double n_sigma,
                                std::vector<double> modes);

// iBUG 68-point index of each point's mirror image.
const std::array<int, kLandmarkCount>& mirror_index();

// Reads an iBUG .pts file (1-based coordinates, as all of 300-W) and returns
// 0-based pixel centres. Errors name the file.
Result<Landmarks> read_pts(const std::string& path);
// Every *.pts in the folders, sorted by path. Errors name the folder.
Result<std::vector<Landmarks>> read_pts_folders(const std::vector<std::string>& folders);

// Errors name the file: unreadable, not JSON, wrong format or version,
// wrong sizes.
Result<PointDistributionModel> load_pdm(const std::string& path);
// The same from the file's text (fuzz/); `path` names it in errors.
Result<PointDistributionModel> parse_pdm_text(std::string_view text, const std::string& path);
Status save_pdm(const std::string& path, const PointDistributionModel& model);

}  // namespace toonface::tracker
