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

  // As detect_scored() on `gray` as it is, with the detector's image pyramid
  // cut to its first `max_levels` levels (0: all of them). Level k sees faces
  // of about kSmallestFacePx * 1.2^k px, so 4 levels cover one octave of face
  // sizes: a scan that only has to find the faces a coarser scan could not
  // see skips the levels that scan already covered.
  // Requires gray.type() == CV_8UC1, max_levels >= 0.
  std::vector<Scored> detect_levels(const cv::Mat& gray, int max_levels, double adjust_threshold);

  // The smallest face dlib's frontal detector finds, in the pixels it scans
  // (its 80x80 px window).
  static constexpr double kSmallestFacePx = 80;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace toonface::tracker
