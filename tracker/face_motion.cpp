#include "tracker/face_motion.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

#include "common/check.hpp"

namespace toonface::tracker {
namespace {

// Brows, nose, eyes and mouth. The jaw line (points 0-16) sits on the face's
// outline, where the flow follows the background as often as the face (with
// it, video14's yaw correlation is 0.60 instead of 0.87).
constexpr int kFirstInnerPoint = 17;
constexpr int kMinFollowedPoints = 20;
// 15 px windows on 3 pyramid levels follow ~60 px of motion at half size,
// a fast head move of a 15 fps webcam.
const cv::Size kWindow(15, 15);
constexpr int kPyramidLevels = 3;
constexpr double kRansacThresholdPx = 2.0;

}  // namespace

FlowPyramid flow_pyramid(const cv::Mat& small) {
  TOONFACE_CHECK(small.type() == CV_8UC1, "flow_pyramid needs an 8-bit grey frame");
  FlowPyramid p;
  p.size = small.size();
  cv::buildOpticalFlowPyramid(small, p.levels, kWindow, kPyramidLevels, true);
  return p;
}

std::optional<cv::Matx23d> face_motion(const FlowPyramid& previous, const FlowPyramid& current,
                                       double scale, const Landmarks& landmarks) {
  TOONFACE_CHECK(!previous.levels.empty() && previous.size == current.size,
                 "face_motion needs the pyramids of two frames of one size");
  TOONFACE_CHECK(scale > 0 && scale <= 1, "face_motion: scale must be in (0, 1]");
  const auto s = static_cast<float>(scale);
  std::vector<cv::Point2f> from_small, to_small;
  for (int i = kFirstInnerPoint; i < kLandmarkCount; ++i)
    from_small.push_back(landmarks.points_px[static_cast<size_t>(i)] * s);
  std::vector<unsigned char> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(previous.levels, current.levels, from_small, to_small, status, error,
                           kWindow, kPyramidLevels);
  std::vector<cv::Point2f> from, to;
  for (size_t i = 0; i < from_small.size(); ++i) {
    if (!status[i]) continue;
    from.push_back(from_small[i] / s);
    to.push_back(to_small[i] / s);
  }
  if (static_cast<int>(from.size()) < kMinFollowedPoints) return std::nullopt;
  const cv::Mat m =
      cv::estimateAffinePartial2D(from, to, cv::noArray(), cv::RANSAC, kRansacThresholdPx);
  if (m.empty()) return std::nullopt;
  return cv::Matx23d(m);
}

cv::Rect move_box(const cv::Rect& box, const cv::Matx23d& m) {
  const double cx = box.x + box.width / 2.0, cy = box.y + box.height / 2.0;
  const double x = m(0, 0) * cx + m(0, 1) * cy + m(0, 2);
  const double y = m(1, 0) * cx + m(1, 1) * cy + m(1, 2);
  const double zoom = std::hypot(m(0, 0), m(1, 0));
  const double w = box.width * zoom, h = box.height * zoom;
  return {static_cast<int>(std::lround(x - w / 2)), static_cast<int>(std::lround(y - h / 2)),
          static_cast<int>(std::lround(w)), static_cast<int>(std::lround(h))};
}

}  // namespace toonface::tracker
