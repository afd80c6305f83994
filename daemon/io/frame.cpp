#include "daemon/io/frame.hpp"

#include <new>

#include "common/check.hpp"

namespace toonface::io {

namespace {

struct AlignedDelete {
  void operator()(std::uint8_t* p) const {
    ::operator delete[](p, std::align_val_t{kFrameAlignmentBytes});
  }
};
using AlignedBuffer = std::unique_ptr<std::uint8_t[], AlignedDelete>;

}  // namespace

struct FrameLease::Storage {
  std::mutex mutex;
  std::size_t buffer_bytes = 0;  // without the padding
  std::vector<AlignedBuffer> buffers;
  std::vector<int> free_indices;
};

FrameLease::FrameLease(std::shared_ptr<Storage> storage, int index, std::uint8_t* data,
                       std::size_t size_bytes)
    : storage_(std::move(storage)), index_(index), data_(data), size_bytes_(size_bytes) {}

FrameLease::FrameLease(FrameLease&& other) noexcept
    : storage_(std::move(other.storage_)),
      index_(other.index_),
      data_(other.data_),
      size_bytes_(other.size_bytes_) {
  other.index_ = -1;
  other.data_ = nullptr;
  other.size_bytes_ = 0;
}

FrameLease& FrameLease::operator=(FrameLease&& other) noexcept {
  if (this != &other) {
    release();
    storage_ = std::move(other.storage_);
    index_ = other.index_;
    data_ = other.data_;
    size_bytes_ = other.size_bytes_;
    other.index_ = -1;
    other.data_ = nullptr;
    other.size_bytes_ = 0;
  }
  return *this;
}

FrameLease::~FrameLease() {
  release();
}

void FrameLease::release() {
  if (!storage_) return;
  {
    std::lock_guard lock(storage_->mutex);
    storage_->free_indices.push_back(index_);
  }
  storage_.reset();
  index_ = -1;
  data_ = nullptr;
  size_bytes_ = 0;
}

int bgr24_stride_bytes(int width_px) {
  TOONFACE_CHECK(width_px >= 1, "bgr24_stride_bytes needs a width");
  return 3 * ((width_px + 15) / 16 * 16);
}

std::size_t bgr24_frame_bytes(int width_px, int height_px) {
  TOONFACE_CHECK(height_px >= 1, "bgr24_frame_bytes needs a height");
  return static_cast<std::size_t>(bgr24_stride_bytes(width_px)) *
         static_cast<std::size_t>(height_px);
}

FramePool::FramePool(int buffer_count, std::size_t buffer_bytes)
    : storage_(std::make_shared<FrameLease::Storage>()) {
  TOONFACE_CHECK(buffer_count >= 1, "FramePool needs at least one buffer");
  TOONFACE_CHECK(buffer_bytes >= 1, "FramePool buffers must not be empty");
  storage_->buffer_bytes = buffer_bytes;
  for (int i = 0; i < buffer_count; ++i) {
    // Zeroed, as the vectors this replaced were.
    storage_->buffers.emplace_back(new (std::align_val_t{kFrameAlignmentBytes})
                                       std::uint8_t[buffer_bytes + kFramePaddingBytes]());
    storage_->free_indices.push_back(buffer_count - 1 - i);
  }
}

std::optional<FrameLease> FramePool::acquire() {
  std::lock_guard lock(storage_->mutex);
  if (storage_->free_indices.empty()) return std::nullopt;
  const int index = storage_->free_indices.back();
  storage_->free_indices.pop_back();
  return FrameLease(storage_, index, storage_->buffers[static_cast<std::size_t>(index)].get(),
                    storage_->buffer_bytes);
}

std::size_t FramePool::buffer_bytes() const {
  return storage_->buffer_bytes;
}

int FramePool::buffer_count() const {
  return static_cast<int>(storage_->buffers.size());
}

int FramePool::free_count() const {
  std::lock_guard lock(storage_->mutex);
  return static_cast<int>(storage_->free_indices.size());
}

}  // namespace toonface::io
