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

  struct Scored {
    cv::Rect box;
    double score = 0;  // the SVM margin; dlib reports faces above 0
  };
  // As detect(), with each box's score; adjust_threshold < 0 also reports
  // weaker candidates (the shape model then decides).
  std::vector<Scored> detect_scored(const cv::Mat& gray, int upsample_times,
                                    double adjust_threshold);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace toonface::tracker
