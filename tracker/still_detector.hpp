// Face candidates in still images from several detectors, each box mapped
// to the framing dlib's shape predictor was trained on (a dlib HOG box).
// Stages, tried in order until one yields an accepted face:
//   0: dlib HOG (upsampled once for small images), boxes as they are;
//   1: OpenCV Haar cascades from opencv-data: frontal, profile, and profile
//      on the mirrored image (the cascade only knows one side), each mapped
//      by the fitted box mapping (models/box_mapping.json);
//   2: dlib HOG on copies rotated by +-kRotationDeg (tilted heads).
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"

namespace toonface::tracker {

inline constexpr const char* kBoxMappingFormat = "toonface-box-mapping";
inline constexpr int kBoxMappingVersion = 1;
inline constexpr int kStillStageCount = 3;
inline constexpr double kRotationDeg = 30.0;

// A detector's box -> a dlib-like box: same centre moved by (dx, dy) box
// widths, side scaled by `scale` (boxes are made square).
struct BoxMap {
  double dx = 0, dy = 0, scale = 1;
  int fitted_on = 0;  // matched faces the medians came from
  cv::Rect apply(const cv::Rect& box) const;
};

struct BoxMappings {
  BoxMap frontal_cascade;
  BoxMap profile_cascade;  // also used, mirrored, for the mirrored image
  std::string data_description;
};

struct StillCandidate {
  cv::Rect box_px;  // dlib-like, in the image
  // Non-zero: found in a copy rotated by this (OpenCV's sign: counter-
  // clockwise on screen) about the image centre; fit there in
  // box_in_rotated_px, then rotate the points back.
  double rotation_deg = 0;
  cv::Rect box_in_rotated_px;
  int stage = 0;
  const char* source = "hog";
};

class StillDetector {
 public:
  // Empty path: stage 1 is skipped (plain dlib plus rotations). Errors name
  // the mapping file or a cascade file that is missing.
  static Result<StillDetector> create(const std::string& box_mapping_path);
  ~StillDetector();
  StillDetector(StillDetector&&) noexcept;
  StillDetector& operator=(StillDetector&&) noexcept;

  // Requires gray CV_8UC1 and 0 <= stage < kStillStageCount. Not thread-safe.
  std::vector<StillCandidate> detect(const cv::Mat& gray, int stage);

  // Raw cascade boxes (unmapped), for fitting the mapping. kind: 0 frontal,
  // 1 profile, 2 profile on the mirrored image (boxes mirrored back).
  std::vector<cv::Rect> cascade_boxes(const cv::Mat& gray, int kind);

 private:
  struct Impl;
  explicit StillDetector(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

Result<BoxMappings> load_box_mappings(const std::string& path);
// The same from the file's text (fuzz/); `path` names it in errors.
Result<BoxMappings> parse_box_mappings_text(std::string_view text, const std::string& path);
Status save_box_mappings(const std::string& path, const BoxMappings& mappings);

// Where the cascades live (Debian's opencv-data).
inline constexpr const char* kCascadeDir = "/usr/share/opencv4/haarcascades";

}  // namespace toonface::tracker
