// Camera frames and who owns their pixels.
//
// A FramePool owns a fixed set of equally sized buffers. A FrameLease is a
// move-only loan of one buffer; it goes back to the pool when the lease is
// destroyed. The pool's storage is shared with its leases, so a lease may
// outlive the FramePool object that issued it.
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
  // Requires buffer_count >= 1 and buffer_bytes >= 1.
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
