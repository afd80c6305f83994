#include "tracker/detector.hpp"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "common/check.hpp"

namespace toonface::tracker {

struct FaceDetector::Impl {
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
};

FaceDetector::FaceDetector() : impl_(std::make_unique<Impl>()) {}
FaceDetector::~FaceDetector() = default;
FaceDetector::FaceDetector(FaceDetector&&) noexcept = default;
FaceDetector& FaceDetector::operator=(FaceDetector&&) noexcept = default;

std::vector<cv::Rect> FaceDetector::detect(const cv::Mat& gray, int upsample_times) {
  std::vector<cv::Rect> boxes;
  for (const Scored& s : detect_scored(gray, upsample_times, 0.0)) boxes.push_back(s.box);
  return boxes;
}

std::vector<FaceDetector::Scored> FaceDetector::detect_scored(const cv::Mat& gray,
                                                              int upsample_times,
                                                              double adjust_threshold) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "FaceDetector::detect needs an 8-bit grey image");
  TOONFACE_CHECK(upsample_times >= 0, "upsample_times must be >= 0");
  cv::Mat work = gray;
  const int factor = 1 << upsample_times;
  if (factor > 1) cv::resize(gray, work, cv::Size(), factor, factor, cv::INTER_LINEAR);
  // The dlib detector only allocates and reads pixels; the library's own
  // exceptions (bad_alloc) are left to abort like any allocation failure.
  const dlib::cv_image<unsigned char> image(work);
  std::vector<dlib::rect_detection> found;
  impl_->detector(image, found, adjust_threshold);
  std::vector<Scored> out;
  for (const auto& d : found) {
    const auto& r = d.rect;
    out.push_back(
        {cv::Rect(static_cast<int>(r.left() / factor), static_cast<int>(r.top() / factor),
                  static_cast<int>(r.width() / factor), static_cast<int>(r.height() / factor)),
         d.detection_confidence});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Scored& a, const Scored& b) { return a.box.area() > b.box.area(); });
  return out;
}

}  // namespace toonface::tracker
