// dlib's HOG + linear SVM frontal face detector.
#pragma once

#include <memory>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace toonface::tracker {

class FaceDetector {
 public:
  FaceDetector();
  ~FaceDetector();
  FaceDetector(FaceDetector&&) noexcept;
  FaceDetector& operator=(FaceDetector&&) noexcept;

  // Requires gray.type() == CV_8UC1. upsample_times: the image is enlarged
  // 2x that many times first (the detector's smallest face is ~80 px).
  // Guarantees: boxes in `gray`'s pixel coordinates, largest first; empty
  // when no face is found. Not thread-safe (the detector keeps scratch
  // buffers).
  std::vector<cv::Rect> detect(const cv::Mat& gray, int upsample_times);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace toonface::tracker
