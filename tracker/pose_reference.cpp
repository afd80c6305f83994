#include "tracker/pose_reference.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <sstream>

namespace toonface::tracker {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

cv::Matx33d rot_x(double a) {
  return {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
}
cv::Matx33d rot_y(double a) {
  return {std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a)};
}
cv::Matx33d rot_z(double a) {
  return {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
}

// CLM's angle -> the standard right-handed angle of its XYZ product. Found
// by correlating CLM's angles with ours on the trusted frames of all ten
// clips (docs/pose.md): its Rx and Ry are standard, its Rz too.
constexpr double kClmSignX = 1, kClmSignY = 1, kClmSignZ = 1;

}  // namespace

cv::Matx33d rotation_from_pose(const HeadPose& pose) {
  return rot_y(pose.yaw_deg / kDegPerRad) * rot_x(-pose.pitch_deg / kDegPerRad) *
         rot_z(pose.roll_deg / kDegPerRad);
}

HeadPose pose_from_rotation(const cv::Matx33d& r) {
  HeadPose pose;
  pose.yaw_deg = std::atan2(r(0, 2), r(2, 2)) * kDegPerRad;
  pose.pitch_deg = std::asin(std::clamp(r(1, 2), -1.0, 1.0)) * kDegPerRad;
  pose.roll_deg = std::atan2(r(1, 0), r(1, 1)) * kDegPerRad;
  return pose;
}

HeadPose view_relative_pose(const HeadPose& camera_relative, const cv::Vec3d& sight) {
  const cv::Vec3d v = sight / cv::norm(sight);
  const cv::Vec3d z(0, 0, 1);
  cv::Vec3d axis = z.cross(v);
  const double s = cv::norm(axis), c = z.dot(v);
  if (s < 1e-12) return camera_relative;
  axis /= s;
  cv::Mat rvec = (cv::Mat_<double>(3, 1) << axis[0], axis[1], axis[2]);
  rvec *= std::atan2(s, c);
  cv::Matx33d to_sight;
  cv::Rodrigues(rvec, to_sight);
  return pose_from_rotation(to_sight.t() * rotation_from_pose(camera_relative));
}

cv::Vec3d line_of_sight(cv::Point2d at_px, cv::Size image_size, double focal_px) {
  return {(at_px.x - (image_size.width - 1) / 2.0) / focal_px,
          (at_px.y - (image_size.height - 1) / 2.0) / focal_px, 1.0};
}

Result<std::vector<ClmFrame>> load_clm_track(const std::string& pose_path,
                                             const std::string& fp_path) {
  std::vector<ClmFrame> frames;
  {
    std::ifstream in(pose_path);
    if (!in) return Error{pose_path + ": cannot open CLM pose track"};
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream f(line);
      double frame = 0, ms = 0, one = 0, tx = 0, ty = 0, tz = 0, rx = 0, ry = 0, rz = 0;
      if (!(f >> frame >> ms >> one >> tx >> ty >> tz >> rx >> ry >> rz))
        return Error{pose_path + ":" + std::to_string(n) + ": not `frame ms 1 Tx Ty Tz Rx Ry Rz`"};
      ClmFrame c;
      c.head_mm = {tx, ty, tz};
      const cv::Matx33d r = rot_x(kClmSignX * rx) * rot_y(kClmSignY * ry) * rot_z(kClmSignZ * rz);
      // CLM's angles behave as relative to the line of sight, whatever the
      // header says (its rigid fit is weak-perspective): on the webcam clips
      // our view-relative PnP yaw correlates with them at 0.97 and at 0.35
      // with them made view-relative by taking out the line of sight
      // (docs/pose.md, "CLM references").
      c.view_relative = pose_from_rotation(r);
      c.camera_relative = c.view_relative;
      if (tz > 0) {
        const HeadPose sight_only = view_relative_pose({0, 0, 0}, c.head_mm);
        // view_relative_pose takes the line of sight out; put it back in.
        c.camera_relative = pose_from_rotation(rotation_from_pose(sight_only).t() * r);
      }
      frames.push_back(c);
    }
  }
  if (fp_path.empty()) return frames;
  std::ifstream in(fp_path);
  if (!in) return Error{fp_path + ": cannot open CLM landmark track"};
  std::string line;
  size_t i = 0;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream f(line);
    double frame = 0, success = 0;
    std::vector<double> v(2 * kLandmarkCount);
    f >> frame >> success;
    for (double& x : v) f >> x;
    if (!f)
      return Error{fp_path + ":" + std::to_string(n) + ": not `frame success x0..x67 y0..y67`"};
    if (i >= frames.size())
      return Error{fp_path + ": more lines than " + pose_path + " (" +
                   std::to_string(frames.size()) + ")"};
    cv::Point2d c(0, 0);
    for (int k = 0; k < kLandmarkCount; ++k) c += cv::Point2d(v[k], v[kLandmarkCount + k]);
    frames[i].success = success != 0;
    frames[i].centroid_px = c / kLandmarkCount;
    ++i;
  }
  // The frame after a failure is CLM's re-initialisation and the one before
  // it already drifting, so both neighbours of a failed frame are distrusted.
  for (size_t k = 0; k < frames.size(); ++k) {
    bool ok = frames[k].success.value_or(false);
    if (k > 0) ok = ok && frames[k - 1].success.value_or(false);
    if (k + 1 < frames.size()) ok = ok && frames[k + 1].success.value_or(false);
    frames[k].fp_trusted = ok;
  }
  return frames;
}

std::vector<bool> trusted_clm_frames(const std::vector<ClmFrame>& track,
                                     const std::vector<std::optional<Landmarks>>& ours,
                                     cv::Size image_size, int first_frame) {
  std::vector<bool> trusted(ours.size(), false);
  for (size_t i = 0; i < ours.size() && i < track.size(); ++i) {
    if (static_cast<int>(i) < first_frame || !ours[i]) continue;
    const ClmFrame& c = track[i];
    if (c.success && !c.fp_trusted) continue;
    cv::Point2d at;
    if (c.centroid_px) {
      at = *c.centroid_px;
    } else {
      if (c.head_mm[2] <= 0) continue;
      at = {(image_size.width - 1) / 2.0 + kClmFocalPx * c.head_mm[0] / c.head_mm[2],
            (image_size.height - 1) / 2.0 + kClmFocalPx * c.head_mm[1] / c.head_mm[2]};
    }
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (const auto& p : ours[i]->points_px) {
      x0 = std::min(x0, p.x), y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
    }
    trusted[i] = at.x >= x0 && at.x <= x1 && at.y >= y0 && at.y <= y1;
  }
  return trusted;
}

AxisAgreement axis_agreement(const std::vector<double>& est, const std::vector<double>& ref) {
  AxisAgreement a;
  const size_t n = std::min(est.size(), ref.size());
  a.frames = static_cast<int>(n);
  if (n == 0) return a;
  double me = 0, mr = 0, abs_sum = 0;
  for (size_t i = 0; i < n; ++i) me += est[i], mr += ref[i], abs_sum += std::abs(est[i] - ref[i]);
  me /= static_cast<double>(n), mr /= static_cast<double>(n);
  a.mae_deg = abs_sum / static_cast<double>(n);
  double ser = 0, srr = 0, see = 0;
  for (size_t i = 0; i < n; ++i) {
    ser += (est[i] - me) * (ref[i] - mr);
    srr += (ref[i] - mr) * (ref[i] - mr);
    see += (est[i] - me) * (est[i] - me);
  }
  a.slope = srr > 0 ? ser / srr : 0;
  a.pearson_r = srr > 0 && see > 0 ? ser / std::sqrt(srr * see) : 0;
  return a;
}

PoseAgreement pose_agreement(const std::vector<HeadPose>& est, const std::vector<HeadPose>& ref) {
  std::vector<double> e[3], r[3];
  for (size_t i = 0; i < std::min(est.size(), ref.size()); ++i) {
    e[0].push_back(est[i].yaw_deg), r[0].push_back(ref[i].yaw_deg);
    e[1].push_back(est[i].pitch_deg), r[1].push_back(ref[i].pitch_deg);
    e[2].push_back(est[i].roll_deg), r[2].push_back(ref[i].roll_deg);
  }
  return {axis_agreement(e[0], r[0]), axis_agreement(e[1], r[1]), axis_agreement(e[2], r[2])};
}

double mae_without_group_offsets_deg(const std::vector<double>& est, const std::vector<double>& ref,
                                     const std::vector<std::string>& group) {
  std::map<std::string, std::vector<double>> differences;
  for (size_t i = 0; i < est.size(); ++i) differences[group[i]].push_back(est[i] - ref[i]);
  double sum = 0;
  size_t n = 0;
  for (auto& [name, d] : differences) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    const double median = d[d.size() / 2];
    for (double x : d) sum += std::abs(x - median), ++n;
  }
  return n ? sum / static_cast<double>(n) : 0;
}

bool meets_pose_goal(const PoseAgreement& a) {
  auto slope_ok = [](const AxisAgreement& x) { return x.slope >= 0.9 && x.slope <= 1.1; };
  return slope_ok(a.yaw) && slope_ok(a.pitch) && slope_ok(a.roll) && a.yaw.mae_deg <= 5 &&
         a.pitch.mae_deg <= 5 && a.roll.mae_deg <= 3;
}

}  // namespace toonface::tracker
