#include "tracker/track_measures.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "common/check.hpp"

namespace toonface::tracker {

Result<std::vector<bool>> still_frames(const std::string& pose_path, size_t n) {
  std::ifstream in(pose_path);
  if (!in) return Error{pose_path + ": cannot open the reference pose file"};
  std::vector<std::array<double, 6>> pose;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    double frame, ms, one;
    std::array<double, 6> p{};
    if (f >> frame >> ms >> one >> p[0] >> p[1] >> p[2] >> p[3] >> p[4] >> p[5]) pose.push_back(p);
  }
  if (pose.empty()) return Error{pose_path + ": no pose lines"};
  std::vector<bool> still(n, false);
  for (size_t t = 2; t + 2 < std::min(n, pose.size()); ++t) {
    bool ok = true;
    for (size_t u = t - 2; u < t + 2 && ok; ++u) {
      for (int k = 0; k < 3; ++k) ok = ok && std::abs(pose[u + 1][k] - pose[u][k]) < 3.0;
      for (int k = 3; k < 6; ++k)
        ok = ok && std::abs(pose[u + 1][k] - pose[u][k]) * 180 / std::numbers::pi < 0.5;
    }
    still[t] = ok;
  }
  return still;
}

double still_face_jitter(const std::vector<std::optional<Landmarks>>& shapes,
                         const std::vector<bool>& still) {
  TOONFACE_CHECK(still.size() == shapes.size(), "still_face_jitter: one flag per shape");
  double sum = 0;
  int count = 0;
  for (size_t t = 1; t + 1 < shapes.size(); ++t) {
    if (!still[t] || !shapes[t - 1] || !shapes[t] || !shapes[t + 1]) continue;
    const Landmarks &a = *shapes[t - 1], &b = *shapes[t], &c = *shapes[t + 1];
    double s = 0;
    for (int i = 0; i < kLandmarkCount; ++i)
      s += cv::norm(a.points_px[i] - 2 * b.points_px[i] + c.points_px[i]);
    sum += s / kLandmarkCount / cv::norm(b.points_px[36] - b.points_px[45]);
    ++count;
  }
  return count ? sum / count : 0;
}

int trailing_frames(const std::vector<double>& raw, const std::vector<double>& smooth,
                    int max_shift) {
  int best = 0;
  double best_r = -2;
  for (int d = -max_shift; d <= max_shift; ++d) {
    std::vector<double> a, b;
    for (int t = 0; t < static_cast<int>(raw.size()); ++t) {
      if (t + d < 0 || t + d >= static_cast<int>(smooth.size())) continue;
      if (std::isnan(raw[t]) || std::isnan(smooth[t + d])) continue;
      a.push_back(raw[t]), b.push_back(smooth[t + d]);
    }
    if (a.size() < 3) continue;
    double ma = 0, mb = 0;
    for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
    ma /= a.size(), mb /= b.size();
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      sab += (a[i] - ma) * (b[i] - mb);
      saa += (a[i] - ma) * (a[i] - ma);
      sbb += (b[i] - mb) * (b[i] - mb);
    }
    const double r = sab / std::sqrt(saa * sbb);
    if (r > best_r) best_r = r, best = d;
  }
  return best;
}

std::vector<MadeClip> small_face_clips(const std::vector<cv::Mat>& gray) {
  std::vector<MadeClip> clips{{"320x240", {}}, {"213x160", {}}, {"1920x1080, quarter size", {}}};
  for (const cv::Mat& g : gray) {
    TOONFACE_CHECK(g.type() == CV_8UC1, "small_face_clips needs grey frames");
    cv::Mat a, b, quarter;
    cv::resize(g, a, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
    cv::resize(g, b, cv::Size(213, 160), 0, 0, cv::INTER_AREA);
    cv::resize(g, quarter, cv::Size(g.cols / 4, g.rows / 4), 0, 0, cv::INTER_AREA);
    cv::Mat big = cv::Mat::zeros(1080, 1920, CV_8UC1);
    quarter.copyTo(big(cv::Rect((1920 - quarter.cols) / 2, (1080 - quarter.rows) / 2, quarter.cols,
                                quarter.rows)));
    clips[0].gray.push_back(a);
    clips[1].gray.push_back(b);
    clips[2].gray.push_back(big);
  }
  return clips;
}

}  // namespace toonface::tracker
