// Frame-to-frame motion of a tracked face, from pyramidal Lucas-Kanade flow
// of its inner landmarks. The tracker moves the fitter's box with it instead
// of re-deriving the box from the landmarks: a box re-derived from the
// landmark bounds slides with yaw and expression and drags the next fit (on
// video14 the yaw's correlation with the CLM reference fell from 0.84 to
// 0.23 that way; with the moved box it is 0.87, docs/tracker.md).
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>
#include <optional>
#include <vector>

#include "tracker/face.hpp"

namespace toonface::tracker {

// One frame's image pyramid with its derivatives, as the flow reads it. Each
// frame's is built once: it is the flow's "current" frame, then the next
// frame's "previous" (cv::calcOpticalFlowPyrLK on two images builds both
// pyramids on every call; reused, the flow costs 0.41 instead of 0.55 ms).
struct FlowPyramid {
  cv::Size size;
  std::vector<cv::Mat> levels;
};

// Requires `small` CV_8UC1 (a frame scaled for the flow).
FlowPyramid flow_pyramid(const cv::Mat& small);

// Requires: `previous` and `current` from flow_pyramid() of frames of one
// size, both scaled by `scale` (0 < scale <= 1); `landmarks` fitted on the
// previous frame, in full-frame pixels.
// Guarantees: the similarity transform (rotation, uniform scale,
// translation; full-frame pixels) that maps the previous frame's face onto
// the current one, robust to a few points that flow wrongly (RANSAC); nullopt
// when fewer than 20 of the 51 inner points could be followed.
std::optional<cv::Matx23d> face_motion(const FlowPyramid& previous, const FlowPyramid& current,
                                       double scale, const Landmarks& landmarks);

// The box moved by `motion`: its centre mapped, its size scaled; the box
// stays axis-aligned (the fitter takes upright boxes).
cv::Rect move_box(const cv::Rect& box, const cv::Matx23d& motion);

}  // namespace toonface::tracker
