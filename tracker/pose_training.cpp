#include "tracker/pose_training.hpp"

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

namespace toonface::tracker {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// Least squares: coefficients c minimising |F c - y|.
PoseFeatures fit_features(const std::vector<PoseFeatures>& features,
                          const std::vector<double>& targets) {
  Eigen::MatrixXd f(static_cast<Eigen::Index>(features.size()), kPoseFeatureCount);
  Eigen::VectorXd y(static_cast<Eigen::Index>(targets.size()));
  for (size_t i = 0; i < features.size(); ++i) {
    for (int j = 0; j < kPoseFeatureCount; ++j) f(static_cast<Eigen::Index>(i), j) = features[i][j];
    y(static_cast<Eigen::Index>(i)) = targets[i];
  }
  const Eigen::VectorXd c = f.colPivHouseholderQr().solve(y);
  PoseFeatures out{};
  for (int j = 0; j < kPoseFeatureCount; ++j) out[j] = c(j);
  return out;
}

// y = intercept + slope * x by least squares.
struct Line {
  double intercept = 0, slope = 0;
};
Line fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const AxisAgreement a = axis_agreement(y, x);
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= static_cast<double>(x.size()), my /= static_cast<double>(x.size());
  return {my - a.slope * mx, a.slope};
}

double tan_deg(double deg) {
  return std::tan(deg / kDegPerRad);
}

}  // namespace

QuadraticPoseMapping fit_quadratic_pose_mapping(const std::vector<PoseSample>& train) {
  std::vector<PoseFeatures> features, roll_features;
  std::vector<double> yaw, pitch, roll;
  for (const PoseSample& s : train) {
    const PoseRatios r = measure_pose_ratios(s.landmarks);
    if (!r.valid) continue;
    features.push_back(pose_features(r));
    roll_features.push_back({1, r.eye_line_deg, 0, 0, 0, 0});
    yaw.push_back(s.reference.yaw_deg);
    pitch.push_back(s.reference.pitch_deg);
    roll.push_back(s.reference.roll_deg);
  }
  QuadraticPoseMapping m;
  m.yaw_deg = fit_features(features, yaw);
  m.pitch_deg = fit_features(features, pitch);
  const PoseFeatures c = fit_features(roll_features, roll);
  m.roll_offset_deg = c[0];
  m.roll_gain = c[1];
  return m;
}

PoseMapping fit_pose_mapping(const std::vector<PoseSample>& train) {
  std::vector<double> tan_pitch, roll, rp, eye;
  std::vector<std::array<double, 3>> yaw_terms;
  std::vector<double> ry;
  for (const PoseSample& s : train) {
    const PoseRatios r = measure_pose_ratios(s.landmarks);
    if (!r.valid) continue;
    const double t = tan_deg(s.reference.yaw_deg), p = s.reference.pitch_deg / kDegPerRad;
    yaw_terms.push_back({1.0, t * std::cos(p), t * std::sin(p)});
    ry.push_back(r.ry_eye);
    tan_pitch.push_back(tan_deg(s.reference.pitch_deg));
    roll.push_back(s.reference.roll_deg);
    rp.push_back(r.rp_eye);
    eye.push_back(r.eye_line_deg);
  }
  PoseMapping m;
  Eigen::MatrixXd f(static_cast<Eigen::Index>(ry.size()), 3);
  Eigen::VectorXd y(static_cast<Eigen::Index>(ry.size()));
  for (size_t i = 0; i < ry.size(); ++i) {
    for (int j = 0; j < 3; ++j) f(static_cast<Eigen::Index>(i), j) = yaw_terms[i][j];
    y(static_cast<Eigen::Index>(i)) = ry[i];
  }
  const Eigen::VectorXd c = f.colPivHouseholderQr().solve(y);
  m.ry_at_zero = c(0), m.ry_per_tan_yaw = c(1), m.ry_per_tan_yaw_sin_pitch = c(2);
  const Line p = fit_line(tan_pitch, rp), e = fit_line(roll, eye);
  m.rp_at_zero = p.intercept, m.rp_per_tan_pitch = p.slope;
  m.eye_line_at_zero_deg = e.intercept, m.eye_line_per_roll = e.slope;
  return m;
}

Result<PoseFitInfo> train_pose_model(const std::vector<PoseSample>& samples,
                                     const std::string& data_description,
                                     const std::string& out_path) {
  std::vector<PoseSample> train;
  for (const PoseSample& s : samples)
    if (!s.held_out) train.push_back(s);
  if (train.size() < 100)
    return Error{out_path + ": only " + std::to_string(train.size()) +
                 " training faces, need at least 100"};

  // Each source's angles against the ratios whose physical sign is known
  // (docs/pose.md): the nose tip moves to the image's left (Ry falls) when
  // the face turns left, rises (Rp falls) when the chin goes up, and the eye
  // line turns clockwise with the roll. All three must be positive.
  std::map<std::string, std::array<std::vector<double>, 6>> by_source;
  for (const PoseSample& s : train) {
    const PoseRatios r = measure_pose_ratios(s.landmarks);
    if (!r.valid) continue;
    auto& v = by_source[s.source];
    v[0].push_back(s.reference.yaw_deg), v[1].push_back(-r.ry_eye);
    v[2].push_back(s.reference.pitch_deg), v[3].push_back(-r.rp_eye);
    v[4].push_back(s.reference.roll_deg), v[5].push_back(r.eye_line_deg);
  }
  for (const auto& [source, v] : by_source) {
    std::fprintf(stderr,
                 "train pose: %-10s %5zu faces: r(yaw, -Ry) = %+.3f, r(pitch, -Rp) = %+.3f, "
                 "r(roll, eye line) = %+.3f\n",
                 source.c_str(), v[0].size(), axis_agreement(v[1], v[0]).pearson_r,
                 axis_agreement(v[3], v[2]).pearson_r, axis_agreement(v[5], v[4]).pearson_r);
  }

  PoseModel model;
  model.mapping = fit_pose_mapping(train);
  std::vector<HeadPose> estimated, reference;
  for (const PoseSample& s : samples) {
    if (!s.held_out) continue;
    estimated.push_back(estimate_pose(s.landmarks, model.mapping));
    reference.push_back(s.reference);
  }
  const PoseAgreement a = pose_agreement(estimated, reference);
  model.fit.data_description = data_description;
  model.fit.train_count = static_cast<int>(train.size());
  model.fit.held_out_count = a.yaw.frames;
  model.fit.held_out_mae_yaw_deg = a.yaw.mae_deg;
  model.fit.held_out_mae_pitch_deg = a.pitch.mae_deg;
  model.fit.held_out_mae_roll_deg = a.roll.mae_deg;
  model.fit.held_out_slope_yaw = a.yaw.slope;
  model.fit.held_out_slope_pitch = a.pitch.slope;
  model.fit.held_out_slope_roll = a.roll.slope;
  std::fprintf(stderr,
               "train pose: %d train, %d held out: MAE yaw %.2f, pitch %.2f, roll %.2f deg; "
               "slope %.3f, %.3f, %.3f\n",
               model.fit.train_count, model.fit.held_out_count, a.yaw.mae_deg, a.pitch.mae_deg,
               a.roll.mae_deg, a.yaw.slope, a.pitch.slope, a.roll.slope);
  if (Status saved = save_pose_model(out_path, model); !saved) return saved.error();
  std::fprintf(stderr, "train pose: wrote %s\n", out_path.c_str());
  return model.fit;
}

}  // namespace toonface::tracker
