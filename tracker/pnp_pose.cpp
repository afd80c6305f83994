#include "tracker/pnp_pose.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "tracker/pose_reference.hpp"

namespace toonface::tracker {
namespace {

using nlohmann::json;

bool rigid_point(int i) {
  return (i >= 17 && i <= 47) || i == 48 || i == 54;
}

}  // namespace

FaceModel3d derive_face_model_3d(const PointDistributionModel& pdm, double depth_scale) {
  const auto& mirror = mirror_index();
  int best = -1;
  double best_score = 0;
  for (size_t m = 0; m < pdm.modes.size() && m < 8; ++m) {
    const ShapeVector& v = pdm.modes[m];
    // Odd under mirroring: v_mirror(i).x == v_i.x and v_mirror(i).y == -v_i.y.
    double odd = 0, even = 0, horizontal = 0, total = 0;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const int j = mirror[i];
      odd += std::pow(v[2 * j] - v[2 * i], 2) + std::pow(v[2 * j + 1] + v[2 * i + 1], 2);
      even += std::pow(v[2 * j] + v[2 * i], 2) + std::pow(v[2 * j + 1] - v[2 * i + 1], 2);
      horizontal += v[2 * i] * v[2 * i];
      total += v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1];
    }
    if (odd > even) continue;  // a mirror-even mode (small 'odd' residual means odd-symmetric)
    const double score = pdm.variances[m] * horizontal / total;
    if (score > best_score) best_score = score, best = static_cast<int>(m);
  }
  FaceModel3d model;
  model.depth_scale = depth_scale;
  model.yaw_mode = best;
  model.data_description = pdm.data_description;
  double rms = 0, mean_x = 0;
  if (best >= 0) {
    for (int i = 0; i < kLandmarkCount; ++i) mean_x += pdm.modes[best][2 * i];
    mean_x /= kLandmarkCount;
    for (int i = 0; i < kLandmarkCount; ++i) rms += std::pow(pdm.modes[best][2 * i] - mean_x, 2);
    rms = std::sqrt(rms / kLandmarkCount);
  }
  std::array<double, kLandmarkCount> z{};
  for (int i = 0; i < kLandmarkCount; ++i)
    z[i] = rms > 0 ? (pdm.modes[best][2 * i] - mean_x) / rms : 0;
  // The mode's sign is arbitrary: the nose tip must be nearer than the ears.
  const double nose_vs_jaw = z[30] - 0.5 * (z[0] + z[16]);
  const double sign = nose_vs_jaw > 0 ? -1 : 1;
  for (int i = 0; i < kLandmarkCount; ++i) {
    model.points[i] = cv::Point3d(pdm.mean[2 * i], pdm.mean[2 * i + 1], sign * depth_scale * z[i]);
  }
  return model;
}

HeadPose estimate_pose_pnp(const FaceModel3d& model, const Landmarks& landmarks,
                           cv::Size image_size, double focal_px) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int i = 0; i < kLandmarkCount; ++i) {
    if (!rigid_point(i)) continue;
    object.push_back(model.points[i]);
    image.emplace_back(landmarks.points_px[i].x, landmarks.points_px[i].y);
  }
  const cv::Matx33d camera(focal_px, 0, (image_size.width - 1) / 2.0, 0, focal_px,
                           (image_size.height - 1) / 2.0, 0, 0, 1);
  cv::Mat rvec, tvec;
  bool solved = false;
  try {
    solved =
        cv::solvePnP(object, image, camera, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP);
  } catch (const cv::Exception&) {
    solved = false;
  }
  if (!solved) return {};
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  // The appearance of a face depends on its rotation from the line of sight,
  // not from the optical axis; the other estimators (and the avatar) see it
  // that way, so the pose is reported view-relative (docs/pose.md).
  const cv::Vec3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  if (t[2] <= 0) return pose_from_rotation(r);
  return view_relative_pose(pose_from_rotation(r), t);
}

Result<FaceModel3d> load_face_model_3d(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open 3D face model file"};
  return parse_face_model_3d_text(std::string(std::istreambuf_iterator<char>(in), {}), path);
}

Result<FaceModel3d> parse_face_model_3d_text(std::string_view text, const std::string& path) {
  try {
    const json doc = json::parse(text);
    if (!doc.is_object() || !doc.contains("format"))
      return Error{path + ": not a 3D face model (no \"format\" key)"};
    const std::string format = doc.at("format").get<std::string>();
    if (format != kFace3dFormat)
      return Error{path + ": wrong format \"" + format + "\", expected \"" + kFace3dFormat + "\""};
    const int version = doc.at("version").get<int>();
    if (version != kFace3dVersion)
      return Error{path + ": wrong format version " + std::to_string(version) + ", expected " +
                   std::to_string(kFace3dVersion)};
    const auto points = doc.at("points").get<std::vector<std::array<double, 3>>>();
    if (points.size() != kLandmarkCount)
      return Error{path + ": " + std::to_string(points.size()) + " points, expected 68"};
    FaceModel3d model;
    for (int i = 0; i < kLandmarkCount; ++i)
      model.points[i] = cv::Point3d(points[i][0], points[i][1], points[i][2]);
    model.depth_scale = doc.at("depth_scale").get<double>();
    model.yaw_mode = doc.at("yaw_mode").get<int>();
    model.data_description = doc.value("data", "");
    return model;
  } catch (const json::exception& e) {
    return Error{path + ": malformed 3D face model (" + std::string(e.what()) + ")"};
  }
}

Status save_face_model_3d(const std::string& path, const FaceModel3d& model) {
  json points = json::array();
  for (const auto& p : model.points) points.push_back({p.x, p.y, p.z});
  const json doc = {{"format", kFace3dFormat},
                    {"version", kFace3dVersion},
                    {"axes", "x image right, y down, z away from the camera; PDM model units"},
                    {"data", model.data_description},
                    {"depth_scale", model.depth_scale},
                    {"yaw_mode", model.yaw_mode},
                    {"points", points}};
  std::ofstream out(path);
  if (!out) return Error{path + ": cannot write 3D face model file"};
  out << doc.dump(1) << "\n";
  if (!out) return Error{path + ": write failed"};
  return Status::success();
}

}  // namespace toonface::tracker
