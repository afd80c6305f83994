#include "daemon/clip_frames.hpp"

#include <opencv2/imgproc.hpp>

#include "daemon/io/frame.hpp"
#include "daemon/io/source.hpp"

namespace toonface::daemon {

Result<ClipFrames> read_clip(const std::string& path, ClipPixels pixels) {
  auto source = io::open_file_source(path, io::FileSourceOptions{});
  if (!source.ok()) return source.error();
  const io::SourceInfo& info = source.value()->info();
  io::FramePool pool(2, io::bgr24_frame_bytes(info.width_px, info.height_px));
  ClipFrames clip;
  clip.fps = info.fps;
  for (;;) {
    auto read = source.value()->read(pool);
    if (!read.ok()) return read.error();
    if (!read.value()) break;
    const io::Frame& f = *read.value();
    // The pool's buffer goes back at the next read: the pixels are copied.
    const cv::Mat bgr(f.height_px, f.width_px, CV_8UC3, f.pixels.data(),
                      static_cast<std::size_t>(f.stride_bytes));
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    clip.gray.push_back(gray);
    if (pixels == ClipPixels::kGreyAndBgr) clip.bgr.push_back(bgr.clone());
    clip.time_us.push_back(f.capture_time_us);
  }
  if (clip.fps <= 0 && clip.time_us.size() > 1)
    clip.fps = 1e6 * static_cast<double>(clip.time_us.size() - 1) /
               static_cast<double>(clip.time_us.back() - clip.time_us.front());
  return clip;
}

}  // namespace toonface::daemon
