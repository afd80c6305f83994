// Comparing what a replay wrote with what `toonface render` draws: a frame
// of a video as ffmpeg decodes it, a rig drawn with one line of a
// --params-log, and how far two pictures differ.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tests/integration/helpers.hpp"

namespace toonface::testing {

// The mean absolute difference per channel, 0..255.
inline double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

// Frame `index` of a video, as ffmpeg decodes it; empty when it cannot.
inline cv::Mat frame_of(const std::string& video, int index, const TempDir& dir) {
  const std::string png = dir / ("frame-" + std::to_string(index) + ".png");
  const auto r = run("ffmpeg -nostdin -loglevel error -y -i " + shell_quote(video) +
                         " -vf 'select=eq(n\\," + std::to_string(index) + ")' -frames:v 1 " + png,
                     dir.path(), "ffmpeg-frame");
  if (r.exit_code != 0) return {};
  return cv::imread(png);
}

// `rig` drawn by `toonface render` with the parameters of one line of a
// replay's --params-log; empty when it cannot.
inline cv::Mat rig_with(const std::string& rig, const nlohmann::json& logged, const TempDir& dir,
                        const std::string& name) {
  std::string cmd = toonface_exe() + " render --rig " + rig + " --out " + (dir / (name + ".png"));
  for (const auto& [param, value] : logged["params"].items())
    cmd += " -p " + param + "=" + std::to_string(value.get<double>());
  const auto r = run(cmd, dir.path(), "render-" + name);
  if (r.exit_code != 0) return {};
  return cv::imread(dir / (name + ".png"));
}

}  // namespace toonface::testing
