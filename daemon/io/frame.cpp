#include "daemon/io/frame.hpp"

#include "common/check.hpp"

namespace toonface::io {

struct FrameLease::Storage {
  std::mutex mutex;
  std::vector<std::vector<std::uint8_t>> buffers;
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

FramePool::FramePool(int buffer_count, std::size_t buffer_bytes)
    : storage_(std::make_shared<FrameLease::Storage>()) {
  TOONFACE_CHECK(buffer_count >= 1, "FramePool needs at least one buffer");
  TOONFACE_CHECK(buffer_bytes >= 1, "FramePool buffers must not be empty");
  storage_->buffers.resize(static_cast<std::size_t>(buffer_count));
  for (int i = 0; i < buffer_count; ++i) {
    storage_->buffers[static_cast<std::size_t>(i)].resize(buffer_bytes);
    storage_->free_indices.push_back(buffer_count - 1 - i);
  }
}

std::optional<FrameLease> FramePool::acquire() {
  std::lock_guard lock(storage_->mutex);
  if (storage_->free_indices.empty()) return std::nullopt;
  const int index = storage_->free_indices.back();
  storage_->free_indices.pop_back();
  auto& buffer = storage_->buffers[static_cast<std::size_t>(index)];
  return FrameLease(storage_, index, buffer.data(), buffer.size());
}

std::size_t FramePool::buffer_bytes() const {
  return storage_->buffers.front().size();
}

int FramePool::buffer_count() const {
  return static_cast<int>(storage_->buffers.size());
}

int FramePool::free_count() const {
  std::lock_guard lock(storage_->mutex);
  return static_cast<int>(storage_->free_indices.size());
}

}  // namespace toonface::io
