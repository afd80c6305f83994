#include "tracker/landmark_fitter.hpp"

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv.h>
#include <dlib/serialize.h>

#include <exception>
#include <filesystem>

#include "common/check.hpp"

namespace toonface::tracker {

struct LandmarkFitter::Impl {
  dlib::shape_predictor predictor;
};

LandmarkFitter::LandmarkFitter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LandmarkFitter::~LandmarkFitter() = default;
LandmarkFitter::LandmarkFitter(LandmarkFitter&&) noexcept = default;
LandmarkFitter& LandmarkFitter::operator=(LandmarkFitter&&) noexcept = default;

Result<LandmarkFitter> LandmarkFitter::load(const std::string& model_path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model_path, ec)) {
    return Error{model_path + ": shape predictor model file not found"};
  }
  auto impl = std::make_unique<Impl>();
  try {
    dlib::deserialize(model_path) >> impl->predictor;
  } catch (const std::exception& e) {
    // dlib's messages span several lines; the first one says what broke.
    std::string what = e.what();
    what = what.substr(0, what.find('\n'));
    return Error{model_path + ": not a dlib shape predictor model (" + what + ")"};
  }
  if (impl->predictor.num_parts() != static_cast<unsigned long>(kLandmarkCount)) {
    return Error{model_path + ": shape predictor has " +
                 std::to_string(impl->predictor.num_parts()) + " points, expected " +
                 std::to_string(kLandmarkCount)};
  }
  return LandmarkFitter(std::move(impl));
}

Landmarks LandmarkFitter::fit(const cv::Mat& gray, const cv::Rect& box) const {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "LandmarkFitter::fit needs an 8-bit grey image");
  const dlib::cv_image<unsigned char> image(gray);
  const dlib::rectangle rect(box.x, box.y, box.x + box.width - 1, box.y + box.height - 1);
  const dlib::full_object_detection shape = impl_->predictor(image, rect);
  Landmarks landmarks;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const dlib::point& q = shape.part(static_cast<unsigned long>(i));
    landmarks.points_px[i] = cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }
  return landmarks;
}

}  // namespace toonface::tracker
