// Second references for head pose and how an estimator is scored against
// them: the CLM-framework tracks beside the shared video clips (another
// tracker's output, not ground truth; docs/pose.md) and the agreement
// figures (MAE and least-squares slope per axis) of `toonface eval -m 10`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "tracker/face.hpp"

namespace toonface::tracker {

// Rotations as 3x3 matrices in camera axes (x image right, y down, z away
// from the camera), object to camera, in the project's Euler convention:
// R = Ry(yaw) * Rx(-pitch) * Rz(roll) (face.hpp for the signs).
cv::Matx33d rotation_from_pose(const HeadPose& pose);
HeadPose pose_from_rotation(const cv::Matx33d& rotation);

// The pose relative to the line of sight instead of the camera axes: the
// rotation that turns the optical axis onto `line_of_sight` (the camera-to-
// face direction, any length > 0) by the shortest arc is taken out. A face
// off the image centre that looks straight at the camera is frontal
// (0, 0, 0) view-relative but turned camera-relative.
HeadPose view_relative_pose(const HeadPose& camera_relative, const cv::Vec3d& line_of_sight);

// The camera-to-face direction of image point `at_px` for a pinhole camera
// with focal length focal_px and the principal point at the image centre.
cv::Vec3d line_of_sight(cv::Point2d at_px, cv::Size image_size, double focal_px);

// One frame of a CLM-framework reference track (`<clip>_pose.txt`, with
// `<clip>_fp.txt` when it exists; format in the data's README.md).
struct ClmFrame {
  cv::Vec3d head_mm;  // T: head position, camera frame, fx = fy = 500
  // CLM's Euler angles in the project's signs. The data says they are
  // relative to the line of sight (docs/pose.md), so they are the reference.
  HeadPose view_relative;
  HeadPose camera_relative;  // the same with the line of sight to head_mm put back in
  // Only from _fp.txt: CLM's own detection flag and its landmarks' centroid
  // (0-based pixels).
  std::optional<bool> success;
  std::optional<cv::Point2d> centroid_px;
  // The frame and its neighbours have success = 1 (false without an _fp.txt;
  // the caller decides then, see trusted_clm_frames).
  bool fp_trusted = false;
};

// CLM's focal length in pixels (SimpleCLM's default, no calibration given).
inline constexpr double kClmFocalPx = 500;

// Reads a pose track and, when fp_path is not empty, its landmark track.
// CLM's angles (XYZ: R = Rx Ry Rz) map onto ours as the matrix product with
// the signs found from the data (docs/pose.md, "CLM references"). Errors name
// the file and line.
Result<std::vector<ClmFrame>> load_clm_track(const std::string& pose_path,
                                             const std::string& fp_path);

// Which frames of a clip to score against CLM: frame i is trusted when CLM
// and our tracker follow the same face there (CLM's landmark centroid, or
// its head position projected with kClmFocalPx when there is no _fp.txt,
// lies inside the bounding box of `ours[i]`), and, when the track has an
// _fp.txt, fp_trusted. first_frame: frames before it are never trusted
// (multi_face's reference follows a face in the background until frame 388).
// Guarantees size == ours.size().
std::vector<bool> trusted_clm_frames(const std::vector<ClmFrame>& track,
                                     const std::vector<std::optional<Landmarks>>& ours,
                                     cv::Size image_size, int first_frame = 0);

// One axis of an estimator against a reference.
struct AxisAgreement {
  int frames = 0;
  double mae_deg = 0;    // mean |estimated - reference|
  double slope = 0;      // least squares estimated = slope * reference + intercept
  double pearson_r = 0;  // 0 when either side is constant
};
struct PoseAgreement {
  AxisAgreement yaw, pitch, roll;
};

// One face with a reference pose, from any source, for fitting and scoring
// pose estimators.
struct PoseSample {
  std::string source;  // "genki", "clm-webcam" or "clm-ytf"
  std::string clip;    // the clip's file stem; "genki4k" for GENKI
  int frame = 0;       // 0-based frame; GENKI: the file number
  Landmarks landmarks;
  cv::Size image_size;
  double focal_px = 0;        // the pinhole camera PnP assumes for this image
  HeadPose reference;         // view-relative (GENKI: its label, docs/pose.md)
  HeadPose reference_camera;  // camera-relative (GENKI: = reference)
  bool held_out = false;      // GENKI's held-out split; always false for clips
};

// Requires estimated.size() == reference.size(); empty input gives zeros.
AxisAgreement axis_agreement(const std::vector<double>& estimated,
                             const std::vector<double>& reference);
PoseAgreement pose_agreement(const std::vector<HeadPose>& estimated,
                             const std::vector<HeadPose>& reference);

// The MAE once each group's (clip's) median difference is taken out: what
// is left after a per-user neutral pose (avatar.calibrate_s). Requires equal
// sizes.
double mae_without_group_offsets_deg(const std::vector<double>& estimated,
                                     const std::vector<double>& reference,
                                     const std::vector<std::string>& group);

// Issue 14's goal: slope 0.9-1.1 on every axis, MAE <= 5 deg yaw and pitch,
// <= 3 deg roll.
bool meets_pose_goal(const PoseAgreement& agreement);

}  // namespace toonface::tracker
