// Which of a camera's formats to capture. Webcams send YUYV (raw) and MJPEG
// (compressed); over USB 2 a 1280x720 or 1920x1080 YUYV stream only fits at
// 5-10 fps, so the same camera gives 30 fps at those sizes only in MJPEG.
// YUYV is preferred when it reaches the rate (no decoding), MJPEG when only
// it does.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace toonface::io {

struct CaptureFormatOffer {
  std::uint32_t fourcc = 0;         // V4L2_PIX_FMT_YUYV or V4L2_PIX_FMT_MJPEG
  int width_px = 0, height_px = 0;  // what the driver gives for the requested size
  double max_fps = 0;               // at that size; 0: the driver does not say
};

// Requires `offers` non-empty, YUYV listed before MJPEG. Guarantees: the
// index of the offer to use: of the offers whose size is nearest the
// requested one (in pixel count), the first that reaches `fps` (within 3%,
// or whose rate is unknown), else the fastest.
std::size_t choose_capture_format(const std::vector<CaptureFormatOffer>& offers, int width_px,
                                  int height_px, double fps);

}  // namespace toonface::io
