// Head pose by perspective-n-point (cv::solvePnP) on a 3D 68-point mean face.
// The mean face is derived by the project (docs/pose.md, "The 3D mean face"):
// x and y are the point distribution model's mean shape; depth is the x
// displacement of the model's yaw mode (to first order a yaw turn by theta
// moves point j by z_j * sin(theta) in x, and mirror training makes that mode
// pure), scaled by one factor fitted on GENKI-4K's training split.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "common/result.hpp"
#include "tracker/face.hpp"
#include "tracker/shape_model.hpp"

namespace toonface::tracker {

inline constexpr const char* kFace3dFormat = "toonface-face3d";
inline constexpr int kFace3dVersion = 1;

// Camera-like axes: x to the image's right, y down, z away from the camera
// (the nose tip has the smallest z). Model units: the PDM's (RMS radius 1).
struct FaceModel3d {
  std::array<cv::Point3d, kLandmarkCount> points{};
  double depth_scale = 1;  // z = depth_scale * (yaw mode x) / |yaw mode x|_rms
  int yaw_mode = -1;       // which PDM mode gave the depth
  std::string data_description;
};

// Requires a PDM trained with mirroring (its modes are mirror-even or -odd).
// Picks the strongest mirror-odd mode whose motion is mostly horizontal.
FaceModel3d derive_face_model_3d(const PointDistributionModel& pdm, double depth_scale);

// Pose in the project's convention (face.hpp), relative to the line of
// sight to the face (pose_reference.hpp: view_relative_pose). focal_px: the camera's focal
// length in pixels (a webcam's is about the image width); the principal
// point is the image centre. Uses the rigid points only (brows, nose, eyes,
// mouth corners): the jaw outline slides with yaw and the lips with speech.
HeadPose estimate_pose_pnp(const FaceModel3d& model, const Landmarks& landmarks,
                           cv::Size image_size, double focal_px);

Result<FaceModel3d> load_face_model_3d(const std::string& path);
// The same from the file's text (fuzz/); `path` names it in errors.
Result<FaceModel3d> parse_face_model_3d_text(std::string_view text, const std::string& path);
Status save_face_model_3d(const std::string& path, const FaceModel3d& model);

}  // namespace toonface::tracker
