// Non-owning views of packed pixel buffers, the currency between the
// renderer (which produces RGBA) and the sinks (which consume it).
#pragma once

#include <cstddef>
#include <cstdint>

namespace toonface {

enum class PixelFormat {
  kBgr24,   // 3 bytes per pixel, B G R (OpenCV's order)
  kRgba32,  // 4 bytes per pixel, R G B A, straight alpha
  kGray8,
};

constexpr int bytes_per_pixel(PixelFormat format) {
  switch (format) {
    case PixelFormat::kBgr24:
      return 3;
    case PixelFormat::kRgba32:
      return 4;
    case PixelFormat::kGray8:
      return 1;
  }
  return 0;
}

// Rows are top-down; stride_bytes >= width_px * bytes_per_pixel(format).
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width_px = 0;
  int height_px = 0;
  int stride_bytes = 0;
  PixelFormat format = PixelFormat::kRgba32;

  const std::uint8_t* row(int y) const {
    return data + static_cast<std::ptrdiff_t>(y) * stride_bytes;
  }
};

}  // namespace toonface
