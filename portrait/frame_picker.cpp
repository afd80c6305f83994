#include "portrait/frame_picker.hpp"

#include <algorithm>

#include "portrait/portrait.hpp"

namespace toonface::portrait {

std::optional<std::string> FramePicker::offer(const FacePoints& points, const cv::Mat& bgr) {
  if (auto why = why_not_portrait(points)) return why;
  const double score = portrait_frame_score(points);
  if (candidates_.empty() || score > best_score_) {
    best_score_ = score;
    bgr.copyTo(best_bgr_);
    best_points_ = points;
  }
  candidates_.emplace_back(score, points);
  return std::nullopt;
}

std::optional<FramePicker::Picked> FramePicker::pick(std::size_t average) const {
  if (candidates_.empty()) return std::nullopt;
  std::vector<std::pair<double, FacePoints>> best = candidates_;
  const std::size_t n = std::clamp<std::size_t>(average, 1, best.size());
  std::partial_sort(best.begin(), best.begin() + static_cast<std::ptrdiff_t>(n), best.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<FacePoints> shapes;
  for (std::size_t i = 0; i < n; ++i) shapes.push_back(best[i].second);
  return Picked{mean_face(shapes), best_bgr_, best_points_, n};
}

}  // namespace toonface::portrait
