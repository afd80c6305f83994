// Camera frames and who owns their pixels.
//
// A FramePool owns a fixed set of equally sized buffers. A FrameLease is a
// move-only loan of one buffer; it goes back to the pool when the lease is
// destroyed. The pool's storage is shared with its leases, so a lease may
// outlive the FramePool object that issued it.
//
// The sources fill them with libswscale, whose vector code converts 16
// pixels at a time and writes whole blocks, past a row's end (measured with
// FFmpeg 5.1: up to 45 bytes, yuv420p to BGR24 at 1 px wide). So a BGR24
// row takes whole 16-pixel blocks (bgr24_stride_bytes): rows packed tighter
// had a row's last block overwrite the start of the next (the 4:2:0
// converters write two rows at a time) and the last row's ran past the
// buffer, 42 bytes past a 2x2 frame's 12, corrupting the heap. Every buffer
// also starts on a 64-byte boundary and has kFramePaddingBytes of writable
// slack after its size_bytes(), for any other path that overruns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "common/image.hpp"

namespace toonface::io {

class FramePool;

inline constexpr std::size_t kFramePaddingBytes = 256;
inline constexpr std::size_t kFrameAlignmentBytes = 64;

// The row stride of the BGR24 frames the sources deliver: whole blocks of
// 16 pixels (3 * 16 bytes; 640 px: 1920 bytes, packed). Requires width_px >= 1.
int bgr24_stride_bytes(int width_px);
// What a pool buffer needs for one such frame: stride * height.
std::size_t bgr24_frame_bytes(int width_px, int height_px);

class FrameLease {
 public:
  FrameLease() = default;
  FrameLease(FrameLease&& other) noexcept;
  FrameLease& operator=(FrameLease&& other) noexcept;
  FrameLease(const FrameLease&) = delete;
  FrameLease& operator=(const FrameLease&) = delete;
  ~FrameLease();

  bool valid() const { return storage_ != nullptr; }
  std::uint8_t* data() const { return data_; }
  std::size_t size_bytes() const { return size_bytes_; }

 private:
  friend class FramePool;
  struct Storage;
  FrameLease(std::shared_ptr<Storage> storage, int index, std::uint8_t* data,
             std::size_t size_bytes);
  void release();

  std::shared_ptr<Storage> storage_;
  int index_ = -1;
  std::uint8_t* data_ = nullptr;
  std::size_t size_bytes_ = 0;
};

// Thread-safe: acquire() may be called from any thread, leases may be
// destroyed on any thread.
class FramePool {
 public:
  // Requires buffer_count >= 1 and buffer_bytes >= 1. Each buffer holds
  // buffer_bytes, plus the padding above.
  FramePool(int buffer_count, std::size_t buffer_bytes);

  // A free buffer, or nullopt when every buffer is on loan (the caller drops
  // the frame and counts it: capture never waits for a free buffer).
  std::optional<FrameLease> acquire();

  std::size_t buffer_bytes() const;
  int buffer_count() const;
  int free_count() const;

 private:
  std::shared_ptr<FrameLease::Storage> storage_;
};

// One captured frame: packed pixels, top-down rows.
struct Frame {
  FrameLease pixels;
  int width_px = 0;
  int height_px = 0;
  int stride_bytes = 0;
  PixelFormat format = PixelFormat::kBgr24;
  std::int64_t capture_time_us = 0;  // source clock, first frame near 0
  // 0-based index of the frame in the source's stream; frames the source
  // consumed but dropped (no free pool buffer) leave gaps.
  std::uint64_t sequence = 0;

  ImageView view() const {
    return ImageView{pixels.data(), width_px, height_px, stride_bytes, format};
  }
};

}  // namespace toonface::io
