#include "tracker/tight_crops.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "common/check.hpp"
#include "tracker/fit_check.hpp"

namespace toonface::tracker {

TightCrop make_tight_crop(const cv::Mat& gray, const Landmarks& truth, double margin, int small_px,
                          int side_px) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "make_tight_crop needs an 8-bit grey image");
  TOONFACE_CHECK(margin > 0 && small_px > 0 && small_px <= side_px, "bad tight crop size");
  const cv::Rect2d b = landmark_bounds(truth);
  const double side = margin * std::max(b.width, b.height);
  const double x0 = b.x + b.width / 2 - side / 2, y0 = b.y + b.height / 2 - side / 2;
  // The crop at the photo's resolution, shrunk with INTER_AREA (a clean
  // box filter), enlarged; the truth follows the same maps.
  cv::Mat big_crop;
  const int crop_side = static_cast<int>(std::ceil(side));
  const cv::Matx23d shift(1, 0, -x0, 0, 1, -y0);
  cv::warpAffine(gray, big_crop, shift, cv::Size(crop_side, crop_side), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  cv::Mat small;
  cv::resize(big_crop, small, cv::Size(small_px, small_px), 0, 0, cv::INTER_AREA);
  TightCrop out;
  cv::resize(small, out.gray, cv::Size(side_px, side_px), 0, 0, cv::INTER_CUBIC);
  // Pixel centres: photo x -> (x - x0 + 0.5) * s - 0.5 in each resize.
  const double s_big = static_cast<double>(side_px) / small_px;
  const double s_first = static_cast<double>(small_px) / crop_side;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const cv::Point2f& p = truth.points_px[static_cast<size_t>(i)];
    const double sx = (p.x - x0 + 0.5) * s_first - 0.5, sy = (p.y - y0 + 0.5) * s_first - 0.5;
    out.truth.points_px[static_cast<size_t>(i)] = cv::Point2f(
        static_cast<float>((sx + 0.5) * s_big - 0.5), static_cast<float>((sy + 0.5) * s_big - 0.5));
  }
  return out;
}

}  // namespace toonface::tracker
