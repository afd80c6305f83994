// Picking a portrait's face out of a stream of frames (a clip, a camera):
// the usable frames (frontal, eyes open: why_not_portrait), each scored by
// portrait_frame_score; the shape is the mean of the best few, the colours
// are sampled in the very best one, of which alone a copy is kept.
#pragma once

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "portrait/descriptors.hpp"

namespace toonface::portrait {

class FramePicker {
 public:
  struct Picked {
    FacePoints shape;        // the mean of the best frames (mean_face)
    cv::Mat bgr;             // the best frame (a copy)
    FacePoints colour_face;  // its landmarks, in its pixels
    std::size_t averaged = 0;
  };

  // Requires `points` in `bgr`'s pixels (CV_8UC3). Returns why the frame is
  // not usable; nullopt when it was taken. Copies `bgr` only when it is the
  // best frame so far. One thread at a time.
  std::optional<std::string> offer(const FacePoints& points, const cv::Mat& bgr);

  std::size_t usable() const { return candidates_.size(); }

  // The mean of the best `average` usable frames (at least 1), the colours'
  // frame the best one; nullopt when no frame was usable.
  std::optional<Picked> pick(std::size_t average) const;

 private:
  std::vector<std::pair<double, FacePoints>> candidates_;  // (score, points)
  double best_score_ = 0;
  cv::Mat best_bgr_;
  FacePoints best_points_{};
};

}  // namespace toonface::portrait
