#include "tracker/face_search.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <opencv2/imgproc.hpp>

#include "common/check.hpp"

namespace toonface::tracker {
namespace {

// A pass on an image larger than this is split into two bands scanned at
// once (a VGA frame at 1x is not split; at 2x, or a 720p frame at 1x, is).
constexpr double kSplitAreaPx = 640.0 * 480.0;
// dlib's pyramid steps by 6/5 a level.
constexpr double kLevelStep = 1.2;

double iou(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

// The same face found in both bands (it lies in their overlap): keep the
// better-scored box.
std::vector<FaceDetector::Scored> merge(std::vector<FaceDetector::Scored> found) {
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<FaceDetector::Scored> kept;
  for (const auto& f : found) {
    const bool duplicate = std::any_of(kept.begin(), kept.end(),
                                       [&](const auto& k) { return iou(k.box, f.box) > 0.5; });
    if (!duplicate) kept.push_back(f);
  }
  return kept;
}

cv::Mat resized(const cv::Mat& gray, double scale) {
  if (scale == 1.0) return gray;
  cv::Mat out;
  cv::resize(gray, out, cv::Size(), scale, scale, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

}  // namespace

std::vector<ScanPass> search_passes(cv::Size frame, double min_face_px) {
  TOONFACE_CHECK(frame.width > 0 && min_face_px > 0, "search_passes needs a frame and a face size");
  std::vector<double> scales{FaceDetector::kSmallestFacePx / min_face_px};
  while (frame.width * scales.back() > kCoarsestScanWidthPx) scales.push_back(scales.back() / 2);
  std::reverse(scales.begin(), scales.end());
  std::vector<ScanPass> passes;
  for (const double s : scales) passes.push_back({s, passes.empty() ? 0 : kLevelsPerOctave});
  return passes;
}

double smallest_face_px(const ScanPass& pass) {
  return FaceDetector::kSmallestFacePx / pass.scale;
}

std::span<const ScanPass> passes_seeing(std::span<const ScanPass> passes, double face_px) {
  for (std::size_t i = 0; i < passes.size(); ++i)
    if (smallest_face_px(passes[i]) <= face_px) return passes.first(i + 1);
  return passes;
}

FaceSearch::Result FaceSearch::run(const cv::Mat& gray, std::span<const ScanPass> passes,
                                   bool stop_at_first_face, double adjust_threshold) {
  TOONFACE_CHECK(gray.type() == CV_8UC1, "FaceSearch needs an 8-bit grey image");
  Result result;
  for (const ScanPass& pass : passes) {
    ++result.passes_run;
    const double to_frame = 1.0 / pass.scale;
    bool face = false;
    for (const FaceDetector::Scored& f : scan(resized(gray, pass.scale), pass, adjust_threshold)) {
      const cv::Rect& b = f.box;
      result.found_px.push_back({cv::Rect(static_cast<int>(std::lround(b.x * to_frame)),
                                          static_cast<int>(std::lround(b.y * to_frame)),
                                          static_cast<int>(std::lround(b.width * to_frame)),
                                          static_cast<int>(std::lround(b.height * to_frame))),
                                 f.score});
      face = face || f.score >= 0;
    }
    if (face && stop_at_first_face) break;
  }
  // A face seen by two passes (at the edge of both octaves) is one face.
  if (result.passes_run > 1) result.found_px = merge(std::move(result.found_px));
  std::stable_sort(result.found_px.begin(), result.found_px.end(),
                   [](const auto& a, const auto& b) { return a.box.area() > b.box.area(); });
  return result;
}

// A pass limited to a few levels only sees faces up to a known size, so two
// bands that overlap by more than that size see every face one of them
// holds whole; a pass over every level cannot be split that way.
std::vector<FaceDetector::Scored> FaceSearch::scan(const cv::Mat& scaled, const ScanPass& pass,
                                                   double adjust_threshold) {
  if (pass.max_levels == 0 || static_cast<double>(scaled.total()) <= kSplitAreaPx)
    return detector_.detect_levels(scaled, pass.max_levels, adjust_threshold);
  const int overlap = static_cast<int>(std::ceil(FaceDetector::kSmallestFacePx *
                                                 std::pow(kLevelStep, pass.max_levels))) +
                      16;
  const int rows = scaled.rows;
  if (rows <= 2 * overlap)
    return detector_.detect_levels(scaled, pass.max_levels, adjust_threshold);
  const int split = rows / 2;
  const cv::Range top(0, std::min(rows, split + overlap / 2));
  const cv::Range bottom(std::max(0, split - overlap / 2), rows);
  // The second band runs on a thread of its own; FaceSearch::run never
  // returns before it ends, so its detector is used by one thread at a time.
  std::future<std::vector<FaceDetector::Scored>> first = std::async(std::launch::async, [&] {
    return second_detector_.detect_levels(scaled.rowRange(top), pass.max_levels, adjust_threshold);
  });
  std::vector<FaceDetector::Scored> found =
      detector_.detect_levels(scaled.rowRange(bottom), pass.max_levels, adjust_threshold);
  for (FaceDetector::Scored& f : found) f.box.y += bottom.start;
  std::vector<FaceDetector::Scored> upper = first.get();
  found.insert(found.end(), upper.begin(), upper.end());
  return merge(std::move(found));
}

}  // namespace toonface::tracker
