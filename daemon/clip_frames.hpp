// A whole clip decoded into memory, for the commands that measure on it
// (eval, eval-expression, bench): each needs the frames more than once or
// in another order than the pipeline would give them.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace toonface::daemon {

struct ClipFrames {
  std::vector<cv::Mat> gray;  // CV_8UC1, every frame
  std::vector<cv::Mat> bgr;   // CV_8UC3, only when asked for (ClipPixels::kGreyAndBgr)
  std::vector<std::int64_t> time_us;
  double fps = 0;  // the file's, else from the timestamps
};
enum class ClipPixels { kGrey, kGreyAndBgr };

// Errors name the file and the problem (as io::open_file_source and its
// reads give them). Any thread; no state is kept.
Result<ClipFrames> read_clip(const std::string& path, ClipPixels pixels = ClipPixels::kGrey);

}  // namespace toonface::daemon
