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

// The part of the frame the flow looks at and the scale it looks at it,
// chosen from the followed face's box: the face and its surroundings (as far
// as the flow can follow a move in one frame), at half size (the whole
// frame's scale before, 320 px wide at least), or an octave finer or
// coarser until the face is kFlowMinFacePx..kFlowMaxFacePx wide where the
// frame allows. The flow's cost then does not grow with the frame: a
// 1920x1080 frame costs what a 640x480 one does.
struct FlowView {
  cv::Rect region_px;  // frame pixels; inside the frame
  double scale = 1;    // flow pixels per frame pixel, <= 1
  bool operator==(const FlowView&) const = default;
};
inline constexpr double kFlowMinFacePx = 32;
inline constexpr double kFlowMaxFacePx = 200;
inline constexpr double kFlowReachPx = 64;  // flow pixels kept around the face

// Requires box_px non-empty, frame non-empty. The region's corners sit on
// multiples of 8/scale, so its pyramid holds the same pixels as the whole
// frame's scaled by `scale` would (but at the region's edges).
FlowView flow_view(const cv::Rect& box_px, cv::Size frame);
// Whether `view` still serves a face in `box_px`: same scale, and the box
// with half a fresh view's margin still inside the region.
bool view_keeps(const FlowView& view, const cv::Rect& box_px, cv::Size frame);

// One frame's image pyramid with its derivatives, in one view, as the flow
// reads it. Each frame's is built once where the view stays: it is the
// flow's "current" frame, then the next frame's "previous"
// (cv::calcOpticalFlowPyrLK on two images builds both pyramids on every
// call; reused, the flow costs 0.41 instead of 0.55 ms).
struct FlowPyramid {
  FlowView view;
  cv::Size size;
  std::vector<cv::Mat> levels;
};

// Requires `gray` CV_8UC1 (a whole frame), `view` from flow_view() for its
// size.
FlowPyramid flow_pyramid(const cv::Mat& gray, const FlowView& view);

// Requires: `previous` and `current` from flow_pyramid() of two frames in
// one view; `landmarks` fitted on the previous frame, in frame pixels.
// Guarantees: the similarity transform (rotation, uniform scale,
// translation; full-frame pixels) that maps the previous frame's face onto
// the current one, robust to a few points that flow wrongly (RANSAC); nullopt
// when fewer than 20 of the 51 inner points could be followed.
std::optional<cv::Matx23d> face_motion(const FlowPyramid& previous, const FlowPyramid& current,
                                       const Landmarks& landmarks);

// The box moved by `motion`: its centre mapped, its size scaled; the box
// stays axis-aligned (the fitter takes upright boxes).
cv::Rect move_box(const cv::Rect& box, const cv::Matx23d& motion);

}  // namespace toonface::tracker
