#include "tracker/shape_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/json_file.hpp"
#include "common/stats.hpp"

namespace toonface::tracker {
namespace {

using nlohmann::json;

ShapeVector to_vector(const Landmarks& l) {
  ShapeVector v{};
  for (int i = 0; i < kLandmarkCount; ++i) {
    v[2 * i] = l.points_px[i].x;
    v[2 * i + 1] = l.points_px[i].y;
  }
  return v;
}

// The shape with its centroid removed and its RMS radius scaled to 1.
ShapeVector normalised(ShapeVector v) {
  double cx = 0, cy = 0;
  for (int i = 0; i < kLandmarkCount; ++i) cx += v[2 * i], cy += v[2 * i + 1];
  cx /= kLandmarkCount, cy /= kLandmarkCount;
  double ss = 0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    v[2 * i] -= cx, v[2 * i + 1] -= cy;
    ss += v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
  }
  const double rms = std::sqrt(ss / kLandmarkCount);
  if (rms > 0)
    for (double& x : v) x /= rms;
  return v;
}

// Least-squares (a, b) with [a -b; b a] * from ~= to, both centred.
std::pair<double, double> similarity(const ShapeVector& from, const ShapeVector& to) {
  double sxx = 0, a = 0, b = 0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const double fx = from[2 * i], fy = from[2 * i + 1], tx = to[2 * i], ty = to[2 * i + 1];
    sxx += fx * fx + fy * fy;
    a += fx * tx + fy * ty;
    b += fx * ty - fy * tx;
  }
  if (sxx <= 0) return {1, 0};
  return {a / sxx, b / sxx};
}

ShapeVector apply(double a, double b, const ShapeVector& v) {
  ShapeVector out{};
  for (int i = 0; i < kLandmarkCount; ++i) {
    const double x = v[2 * i], y = v[2 * i + 1];
    out[2 * i] = a * x - b * y;
    out[2 * i + 1] = b * x + a * y;
  }
  return out;
}

Landmarks mirrored(const Landmarks& l) {
  Landmarks out;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const cv::Point2f p = l.points_px[mirror_index()[i]];
    out.points_px[i] = cv::Point2f(-p.x, p.y);
  }
  return out;
}

}  // namespace

const std::array<int, kLandmarkCount>& mirror_index() {
  static const std::array<int, kLandmarkCount> index = [] {
    std::array<int, kLandmarkCount> m{};
    for (int i = 0; i <= 16; ++i) m[i] = 16 - i;                            // jaw
    for (int i = 17; i <= 26; ++i) m[i] = 43 - i;                           // brows
    for (int i = 27; i <= 30; ++i) m[i] = i;                                // nose bridge
    for (int i = 31; i <= 35; ++i) m[i] = 66 - i;                           // nostrils
    const int eyes[12] = {45, 44, 43, 42, 47, 46, 39, 38, 37, 36, 41, 40};  // 36..47
    for (int i = 0; i < 12; ++i) m[36 + i] = eyes[i];
    for (int i = 48; i <= 54; ++i) m[i] = 102 - i;  // outer upper lip
    for (int i = 55; i <= 59; ++i) m[i] = 114 - i;  // outer lower lip
    for (int i = 60; i <= 64; ++i) m[i] = 124 - i;  // inner upper lip
    for (int i = 65; i <= 67; ++i) m[i] = 132 - i;  // inner lower lip
    return m;
  }();
  return index;
}

Result<PointDistributionModel> train_pdm(const std::vector<Landmarks>& shapes,
                                         const std::string& data_description,
                                         const PdmTrainingOptions& options) {
  if (shapes.size() < 10) {
    return Error{"PDM training: " + std::to_string(shapes.size()) +
                 " shapes given, at least 10 needed (" + data_description + ")"};
  }
  std::vector<ShapeVector> aligned;
  for (const Landmarks& l : shapes) {
    aligned.push_back(to_vector(l));
    if (options.mirror) aligned.push_back(to_vector(mirrored(l)));
  }
  for (ShapeVector& v : aligned) v = normalised(v);

  // Generalised Procrustes: align all to the mean, re-estimate, repeat.
  ShapeVector mean = aligned.front();
  for (int round = 0; round < 10; ++round) {
    ShapeVector next{};
    for (ShapeVector& v : aligned) {
      const auto [a, b] = similarity(v, mean);
      v = apply(a, b, v);
      for (int k = 0; k < kShapeDims; ++k) next[k] += v[k];
    }
    for (double& x : next) x /= static_cast<double>(aligned.size());
    mean = normalised(next);
  }
  // Procrustes leaves the mean's orientation arbitrary (it starts from the
  // first shape): turn it upright, eye line horizontal, so the model's axes
  // are the image's (the 3D mean face and the PnP roll rely on it).
  {
    double lx = 0, ly = 0, rx = 0, ry = 0;
    for (int i = 36; i < 42; ++i) lx += mean[2 * i], ly += mean[2 * i + 1];
    for (int i = 42; i < 48; ++i) rx += mean[2 * i], ry += mean[2 * i + 1];
    const double angle = std::atan2(ry - ly, rx - lx);
    mean = apply(std::cos(-angle), std::sin(-angle), mean);
  }
  // Tangent space: each shape aligned to the final mean and scaled so its
  // projection onto the mean is the mean's own length.
  const int n = static_cast<int>(aligned.size());
  Eigen::MatrixXd data(n, kShapeDims);
  for (int s = 0; s < n; ++s) {
    const auto [a, b] = similarity(aligned[s], mean);
    const ShapeVector v = apply(a, b, aligned[s]);
    for (int k = 0; k < kShapeDims; ++k) data(s, k) = v[k] - mean[k];
  }
  const Eigen::MatrixXd covariance = data.transpose() * data / std::max(1, n - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  if (eigen.info() != Eigen::Success) return Error{"PDM training: eigen decomposition failed"};
  const Eigen::VectorXd values = eigen.eigenvalues().reverse();
  const Eigen::MatrixXd vectors = eigen.eigenvectors().rowwise().reverse();
  const double total = values.sum();

  PointDistributionModel model;
  model.mean = mean;
  model.data_description = data_description;
  model.train_count = n;
  double kept = 0;
  for (int m = 0; m < std::min(options.max_modes, kShapeDims); ++m) {
    if (kept >= options.variance_kept * total) break;
    ShapeVector mode{};
    for (int k = 0; k < kShapeDims; ++k) mode[k] = vectors(k, m);
    model.modes.push_back(mode);
    model.variances.push_back(values(m));
    kept += values(m);
  }
  std::vector<double> residuals, distances;
  for (const Landmarks& l : shapes) {
    const ShapeParams p = project(model, l);
    residuals.push_back(residual_rms(p));
    distances.push_back(mahalanobis2(model, p.modes));
  }
  model.residual_rms_p99 = percentile(residuals, 0.99);
  model.mahalanobis2_p99 = percentile(distances, 0.99);
  return model;
}

ShapeParams project(const PointDistributionModel& model, const Landmarks& landmarks) {
  ShapeVector x = to_vector(landmarks);
  double cx = 0, cy = 0;
  for (int i = 0; i < kLandmarkCount; ++i) cx += x[2 * i], cy += x[2 * i + 1];
  cx /= kLandmarkCount, cy /= kLandmarkCount;
  for (int i = 0; i < kLandmarkCount; ++i) x[2 * i] -= cx, x[2 * i + 1] -= cy;

  ShapeParams params;
  params.modes.assign(model.modes.size(), 0.0);
  ShapeVector instance = model.mean;
  ShapeVector y{};
  double a = 1, b = 0;
  for (int round = 0; round < 3; ++round) {
    std::tie(a, b) = similarity(instance, x);
    const double s2 = a * a + b * b;
    // Inverse of [a -b; b a] is [a b; -b a] / s2.
    y = apply(a / s2, -b / s2, x);
    for (size_t m = 0; m < model.modes.size(); ++m) {
      double dot = 0;
      for (int k = 0; k < kShapeDims; ++k) dot += model.modes[m][k] * (y[k] - model.mean[k]);
      params.modes[m] = dot;
    }
    instance = model.mean;
    for (size_t m = 0; m < model.modes.size(); ++m)
      for (int k = 0; k < kShapeDims; ++k) instance[k] += params.modes[m] * model.modes[m][k];
  }
  for (int k = 0; k < kShapeDims; ++k) params.residual[k] = y[k] - instance[k];
  params.rigid.scale = std::sqrt(a * a + b * b);
  params.rigid.rotation_rad = std::atan2(b, a);
  params.rigid.tx_px = cx;
  params.rigid.ty_px = cy;
  return params;
}

Landmarks reconstruct(const PointDistributionModel& model, const ShapeParams& params) {
  TOONFACE_CHECK(params.modes.size() == model.modes.size(), "mode count mismatch");
  ShapeVector q = model.mean;
  for (size_t m = 0; m < model.modes.size(); ++m)
    for (int k = 0; k < kShapeDims; ++k) q[k] += params.modes[m] * model.modes[m][k];
  for (int k = 0; k < kShapeDims; ++k) q[k] += params.residual[k];
  const double a = params.rigid.scale * std::cos(params.rigid.rotation_rad);
  const double b = params.rigid.scale * std::sin(params.rigid.rotation_rad);
  const ShapeVector p = apply(a, b, q);
  Landmarks out;
  for (int i = 0; i < kLandmarkCount; ++i) {
    out.points_px[i] = cv::Point2f(static_cast<float>(p[2 * i] + params.rigid.tx_px),
                                   static_cast<float>(p[2 * i + 1] + params.rigid.ty_px));
  }
  return out;
}

double mahalanobis2(const PointDistributionModel& model, const std::vector<double>& modes) {
  double d = 0;
  for (size_t m = 0; m < modes.size() && m < model.variances.size(); ++m)
    d += modes[m] * modes[m] / model.variances[m];
  return d;
}

double residual_rms(const ShapeParams& params) {
  double ss = 0;
  for (double r : params.residual) ss += r * r;
  return std::sqrt(ss / kLandmarkCount);
}

std::vector<double> clamp_modes(const PointDistributionModel& model, double n_sigma,
                                std::vector<double> modes) {
  for (size_t m = 0; m < modes.size() && m < model.variances.size(); ++m) {
    const double limit = n_sigma * std::sqrt(model.variances[m]);
    modes[m] = std::clamp(modes[m], -limit, limit);
  }
  return modes;
}

Result<Landmarks> read_pts(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open .pts file"};
  std::string line;
  bool opened = false;
  while (std::getline(in, line)) {
    if (line.find('{') != std::string::npos) {
      opened = true;
      break;
    }
  }
  if (!opened) return Error{path + ": not an iBUG .pts file (no '{')"};
  Landmarks l;
  for (auto& p : l.points_px) {
    if (!(in >> p.x >> p.y)) return Error{path + ": fewer than 68 points"};
    p -= cv::Point2f(1, 1);  // 300-W is 1-based (MATLAB pixel centres)
  }
  return l;
}

Result<std::vector<Landmarks>> read_pts_folders(const std::vector<std::string>& folders) {
  std::vector<std::string> paths;
  for (const std::string& folder : folders) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec)) return Error{folder + ": not a folder"};
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec))
      if (entry.path().extension() == ".pts") paths.push_back(entry.path().string());
  }
  std::sort(paths.begin(), paths.end());
  std::vector<Landmarks> shapes;
  for (const std::string& p : paths) {
    Result<Landmarks> l = read_pts(p);
    if (!l) return l.error();
    shapes.push_back(*l);
  }
  return shapes;
}

Result<PointDistributionModel> load_pdm(const std::string& path) {
  Result<std::string> text = read_regular_file(path, kMaxJsonModelBytes, "shape model file");
  if (!text.ok()) return text.error();
  return parse_pdm(text.value(), path);
}

Result<PointDistributionModel> parse_pdm(std::string_view json_text, const std::string& path) {
  Result<json> parsed = parse_json(json_text, path);
  if (!parsed.ok()) return parsed.error();
  const json doc = std::move(parsed).value();
  try {
    if (!doc.is_object() || !doc.contains("format"))
      return Error{path + ": not a shape model (no \"format\" key)"};
    const std::string format = doc.at("format").get<std::string>();
    if (format != kPdmFormat)
      return Error{path + ": wrong format \"" + format + "\", expected \"" + kPdmFormat + "\""};
    const int version = doc.at("version").get<int>();
    if (version != kPdmVersion)
      return Error{path + ": wrong format version " + std::to_string(version) + ", expected " +
                   std::to_string(kPdmVersion)};
    PointDistributionModel model;
    const auto mean = doc.at("mean").get<std::vector<double>>();
    if (mean.size() != kShapeDims)
      return Error{path + ": mean has " + std::to_string(mean.size()) + " values, expected " +
                   std::to_string(kShapeDims)};
    std::copy(mean.begin(), mean.end(), model.mean.begin());
    model.variances = doc.at("variances").get<std::vector<double>>();
    const auto modes = doc.at("modes").get<std::vector<std::vector<double>>>();
    if (modes.size() != model.variances.size())
      return Error{path + ": " + std::to_string(modes.size()) + " modes but " +
                   std::to_string(model.variances.size()) + " variances"};
    for (const auto& m : modes) {
      if (m.size() != kShapeDims) return Error{path + ": a mode has the wrong length"};
      ShapeVector v{};
      std::copy(m.begin(), m.end(), v.begin());
      model.modes.push_back(v);
    }
    for (double v : model.variances)
      if (!(v > 0)) return Error{path + ": a mode variance is not positive"};
    model.residual_rms_p99 = doc.at("residual_rms_p99").get<double>();
    model.mahalanobis2_p99 = doc.at("mahalanobis2_p99").get<double>();
    model.data_description = doc.value("data", "");
    model.train_count = doc.value("train_count", 0);
    return model;
  } catch (const json::exception& e) {
    return Error{path + ": malformed shape model (" + std::string(e.what()) + ")"};
  }
}

Status save_pdm(const std::string& path, const PointDistributionModel& model) {
  json modes = json::array();
  for (const auto& m : model.modes) modes.push_back(std::vector<double>(m.begin(), m.end()));
  const json doc = {
      {"format", kPdmFormat},
      {"version", kPdmVersion},
      {"data", model.data_description},
      {"train_count", model.train_count},
      {"points", "iBUG 68, 0-based pixel centres; vectors are x0 y0 x1 y1 ..."},
      {"mean", std::vector<double>(model.mean.begin(), model.mean.end())},
      {"variances", model.variances},
      {"modes", modes},
      {"residual_rms_p99", model.residual_rms_p99},
      {"mahalanobis2_p99", model.mahalanobis2_p99},
  };
  std::ofstream out(path);
  if (!out) return Error{path + ": cannot write shape model file"};
  out << doc.dump() << "\n";
  if (!out) return Error{path + ": write failed"};
  return Status::success();
}

}  // namespace toonface::tracker
