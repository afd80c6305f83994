#include "tracker/pose_training.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "tracker/face_tracker.hpp"
#include "tracker/genki_files.hpp"
#include "tracker/training_progress.hpp"

namespace toonface::tracker {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

struct Label {
  double yaw_rad, pitch_rad, roll_rad;
};

struct Sample {
  PoseRatios ratios;
  Label label;
  bool held_out;
};

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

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

}  // namespace

Result<PoseFitInfo> train_pose_model(const std::string& genki_dir, const std::string& out_path,
                                     const PoseTrainingOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(genki_dir);
  Result<std::vector<GenkiLabel>> read = read_genki_labels((dir / "labels.txt").string());
  if (!read) return read.error();
  std::vector<Label> labels;
  for (const GenkiLabel& l : read.value()) labels.push_back({l.yaw_rad, l.pitch_rad, l.roll_rad});
  Result<std::set<std::string>> dropped =
      read_genki_carryovers((dir / "carryover_duplicates.txt").string());
  if (!dropped) return dropped.error();

  TrackerSettings settings;
  settings.shape_model_path = options.shape_model_path;
  Result<std::unique_ptr<FaceTracker>> tracker = FaceTracker::create(settings);
  if (!tracker) return tracker.error();

  // Identical files are the same photo: the whole group goes to the side of
  // its first member so the held-out set does not leak.
  std::map<std::string, int> first_with_bytes;
  std::vector<Sample> samples;
  int missing = 0, detected = 0, mapped = 0;
  const int n = static_cast<int>(labels.size());
  ProgressDisplay progress("train pose: fitting landmarks", static_cast<size_t>(std::max(n, 1)));
  for (int i = 1; i <= n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "file%04d.jpg", i);
    progress.update(static_cast<size_t>(i - 1), name);
    if (dropped->count(name) != 0) continue;
    const std::string path = (dir / name).string();
    const std::string bytes = read_file_bytes(path);
    if (bytes.empty()) {
      ++missing;
      continue;
    }
    const int group = first_with_bytes.emplace(bytes, i).first->second;
    cv::Mat gray = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data())),
        cv::IMREAD_GRAYSCALE);
    if (gray.empty()) return Error{path + ": cannot decode image"};
    cv::Mat work;
    cv::resize(gray, work, cv::Size(options.work_size_px, options.work_size_px), 0, 0,
               cv::INTER_CUBIC);
    std::vector<Face> faces;
    if (options.detect_in_crops) faces = (*tracker)->find_faces(work, false);
    if (faces.empty()) {
      faces = (*tracker)->find_faces(work, true);
      ++mapped;
    } else {
      ++detected;
    }
    const PoseRatios ratios = measure_pose_ratios(faces.front().landmarks);
    if (!ratios.valid) continue;
    samples.push_back(
        {ratios, labels[static_cast<size_t>(i - 1)], group % options.held_out_every == 0});
  }
  progress.finish(std::to_string(samples.size()) + " usable pictures");
  if (missing > 0)
    std::fprintf(stderr, "train pose: %d pictures missing in %s\n", missing, genki_dir.c_str());
  if (samples.size() < 100) {
    return Error{genki_dir + ": only " + std::to_string(samples.size()) +
                 " usable pictures, need at least 100"};
  }

  // GENKI does not document its signs. Each ratio has a physical sign: the
  // eye line's angle is clockwise-positive, the nose tip moves to the image's
  // left (Ry < 0) when the face turns left and up (Rp < 0) when the chin
  // rises. A label that correlates with the project's direction keeps its sign.
  std::vector<double> lyaw, lpitch, lroll, ry, rp, roll;
  for (const Sample& s : samples) {
    if (s.held_out) continue;
    lyaw.push_back(s.label.yaw_rad);
    lpitch.push_back(s.label.pitch_rad);
    lroll.push_back(s.label.roll_rad);
    ry.push_back(-s.ratios.ry);
    rp.push_back(-s.ratios.rp);
    roll.push_back(s.ratios.eye_line_deg);
  }
  const double r_yaw = pearson(lyaw, ry), r_pitch = pearson(lpitch, rp),
               r_roll = pearson(lroll, roll);
  const double sign_yaw = r_yaw >= 0 ? 1 : -1, sign_pitch = r_pitch >= 0 ? 1 : -1,
               sign_roll = r_roll >= 0 ? 1 : -1;
  std::fprintf(stderr,
               "train pose: r(label yaw, -Ry) = %+.3f, r(label pitch, -Rp) = %+.3f, "
               "r(label roll, eye line) = %+.3f -> project = %+g*yaw, %+g*pitch, %+g*roll\n",
               r_yaw, r_pitch, r_roll, sign_yaw, sign_pitch, sign_roll);
  auto target = [&](const Label& l) {
    return HeadPose{sign_yaw * l.yaw_rad * kDegPerRad, sign_pitch * l.pitch_rad * kDegPerRad,
                    sign_roll * l.roll_rad * kDegPerRad};
  };

  std::vector<PoseFeatures> features;
  std::vector<double> yaw, pitch, roll_target, roll_measured;
  for (const Sample& s : samples) {
    if (s.held_out) continue;
    const HeadPose t = target(s.label);
    features.push_back(pose_features(s.ratios));
    yaw.push_back(t.yaw_deg);
    pitch.push_back(t.pitch_deg);
    roll_target.push_back(t.roll_deg);
    roll_measured.push_back(s.ratios.eye_line_deg);
  }
  PoseModel model;
  model.mapping.yaw_deg = fit_features(features, yaw);
  model.mapping.pitch_deg = fit_features(features, pitch);
  {
    std::vector<PoseFeatures> roll_features;
    for (double r : roll_measured) roll_features.push_back({1, r, 0, 0, 0, 0});
    const PoseFeatures c = fit_features(roll_features, roll_target);
    model.mapping.roll_offset_deg = c[0];
    model.mapping.roll_gain = c[1];
  }

  double mae_yaw = 0, mae_pitch = 0, mae_roll = 0, base_yaw = 0, base_pitch = 0, base_roll = 0;
  double mean_yaw = 0, mean_pitch = 0, mean_roll = 0;
  for (size_t i = 0; i < yaw.size(); ++i) {
    mean_yaw += yaw[i] / static_cast<double>(yaw.size());
    mean_pitch += pitch[i] / static_cast<double>(yaw.size());
    mean_roll += roll_target[i] / static_cast<double>(yaw.size());
  }
  int held_out = 0;
  for (const Sample& s : samples) {
    if (!s.held_out) continue;
    ++held_out;
    const HeadPose t = target(s.label);
    const HeadPose p = map_pose(s.ratios, model.mapping);
    mae_yaw += std::abs(p.yaw_deg - t.yaw_deg);
    mae_pitch += std::abs(p.pitch_deg - t.pitch_deg);
    mae_roll += std::abs(p.roll_deg - t.roll_deg);
    base_yaw += std::abs(mean_yaw - t.yaw_deg);
    base_pitch += std::abs(mean_pitch - t.pitch_deg);
    base_roll += std::abs(mean_roll - t.roll_deg);
  }
  const double h = std::max(held_out, 1);
  model.fit.train_count = static_cast<int>(yaw.size());
  model.fit.held_out_count = held_out;
  model.fit.held_out_mae_yaw_deg = mae_yaw / h;
  model.fit.held_out_mae_pitch_deg = mae_pitch / h;
  model.fit.held_out_mae_roll_deg = mae_roll / h;
  std::ostringstream description;
  description << "GENKI-4K (" << samples.size() << " of " << n << " crops; " << dropped->size()
              << " carry-over duplicates dropped), enlarged to " << options.work_size_px << " px, "
              << (options.detect_in_crops ? "dlib HOG box (mapped crop box when none: " +
                                                std::to_string(mapped) + " crops)"
                                          : std::string("mapped crop box"))
              << ", dlib 68-point landmarks; held out: duplicate groups whose first file number "
                 "is a multiple of "
              << options.held_out_every << "; GENKI signs converted: yaw " << sign_yaw << ", pitch "
              << sign_pitch << ", roll " << sign_roll
              << "; least squares, quadratic in (Ry, Rp) for yaw and pitch, gain+offset for roll";
  model.fit.data_description = description.str();
  std::fprintf(stderr,
               "train pose: %d train, %d held out (detector box %d, mapped crop box %d)\n"
               "train pose: held-out MAE yaw %.2f, pitch %.2f, roll %.2f deg "
               "(predicting the mean: %.2f, %.2f, %.2f)\n",
               model.fit.train_count, held_out, detected, mapped, model.fit.held_out_mae_yaw_deg,
               model.fit.held_out_mae_pitch_deg, model.fit.held_out_mae_roll_deg, base_yaw / h,
               base_pitch / h, base_roll / h);

  if (Status saved = save_pose_model(out_path, model); !saved) return saved.error();
  std::fprintf(stderr, "train pose: wrote %s\n", out_path.c_str());
  return model.fit;
}

}  // namespace toonface::tracker
