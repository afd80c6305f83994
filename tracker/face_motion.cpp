#include "tracker/face_motion.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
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

FlowView flow_view(const cv::Rect& box_px, cv::Size frame) {
  TOONFACE_CHECK(!box_px.empty() && !frame.empty(), "flow_view needs a box and a frame");
  // Half size is plenty for a webcam's face (and what the tracker's figures
  // were measured at); a face too small or too big for that is followed an
  // octave finer or coarser.
  double scale = std::max(0.5, std::min(1.0, 320.0 / frame.width));
  while (box_px.width * scale < kFlowMinFacePx && scale < 1) scale = std::min(1.0, scale * 2);
  while (box_px.width * scale > kFlowMaxFacePx) scale /= 2;
  // The flow follows about 7 px x 2^3 levels in its own pixels; a face
  // width each side, and never less than that reach, covers it.
  const int margin = std::max(box_px.width, static_cast<int>(std::ceil(kFlowReachPx / scale)));
  // Corners on multiples of the coarsest pyramid level's pixel: the levels
  // then hold what the whole frame's pyramid would, away from the edges.
  const int align = std::max(1, static_cast<int>(std::lround((1 << kPyramidLevels) / scale)));
  auto down = [align](int v) { return v >= 0 ? v / align * align : 0; };
  auto up = [align](int v) { return (v + align - 1) / align * align; };
  const int x0 = std::max(0, down(box_px.x - margin)), y0 = std::max(0, down(box_px.y - margin));
  const int x1 = std::min(frame.width, up(box_px.x + box_px.width + margin));
  const int y1 = std::min(frame.height, up(box_px.y + box_px.height + margin));
  FlowView v;
  v.scale = scale;
  // A box off the frame still gets a (small) region at the nearest edge.
  v.region_px = cv::Rect(std::min(x0, frame.width - 1), std::min(y0, frame.height - 1),
                         std::max(1, x1 - std::min(x0, frame.width - 1)),
                         std::max(1, y1 - std::min(y0, frame.height - 1)));
  return v;
}

bool view_keeps(const FlowView& view, const cv::Rect& box_px, cv::Size frame) {
  const FlowView fresh = flow_view(box_px, frame);
  if (fresh.scale != view.scale) return false;
  // Half the margin a fresh view gives is left on every side: the flow
  // still reaches a move of a face width / 2 (beyond what one frame moves),
  // and the pyramid is rebuilt only every few frames of a steady move.
  const int half = std::max(box_px.width, static_cast<int>(kFlowReachPx / view.scale)) / 2;
  const cv::Rect inner = cv::Rect(box_px.x - half, box_px.y - half, box_px.width + 2 * half,
                                  box_px.height + 2 * half) &
                         cv::Rect(0, 0, frame.width, frame.height);
  return (inner & view.region_px) == inner;
}

FlowPyramid flow_pyramid(const cv::Mat& gray, const FlowView& view) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "flow_pyramid needs an 8-bit grey frame");
  TOONFACE_CHECK((view.region_px & cv::Rect(0, 0, gray.cols, gray.rows)) == view.region_px &&
                     view.scale > 0 && view.scale <= 1,
                 "flow_pyramid: the view must lie inside the frame");
  FlowPyramid p;
  p.view = view;
  const cv::Mat region = gray(view.region_px);
  cv::Mat small = region;
  if (view.scale < 1) cv::resize(region, small, cv::Size(), view.scale, view.scale, cv::INTER_AREA);
  p.size = small.size();
  // A sliver at the frame's edge has nothing to follow: no levels, and the
  // tracker frames the next fit from the landmarks instead.
  if (small.cols < kWindow.width || small.rows < kWindow.height) return p;
  cv::buildOpticalFlowPyramid(small, p.levels, kWindow, kPyramidLevels, true);
  return p;
}

std::optional<cv::Matx23d> face_motion(const FlowPyramid& previous, const FlowPyramid& current,
                                       const Landmarks& landmarks) {
  TOONFACE_CHECK(
      !previous.levels.empty() && previous.view == current.view && previous.size == current.size,
      "face_motion needs the pyramids of two frames in one view");
  const auto s = static_cast<float>(current.view.scale);
  const cv::Point2f origin(static_cast<float>(current.view.region_px.x),
                           static_cast<float>(current.view.region_px.y));
  std::vector<cv::Point2f> from_small, to_small;
  for (int i = kFirstInnerPoint; i < kLandmarkCount; ++i)
    from_small.push_back((landmarks.points_px[static_cast<size_t>(i)] - origin) * s);
  std::vector<unsigned char> status;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(previous.levels, current.levels, from_small, to_small, status, error,
                           kWindow, kPyramidLevels);
  std::vector<cv::Point2f> from, to;
  for (size_t i = 0; i < from_small.size(); ++i) {
    if (!status[i]) continue;
    from.push_back(from_small[i] / s + origin);
    to.push_back(to_small[i] / s + origin);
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
