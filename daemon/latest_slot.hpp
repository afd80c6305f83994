// A one-value hand-over between two threads.
//
// In kOverwrite mode (live capture) publish() never waits: an unread value
// is replaced and counted as dropped, so a slow consumer never stalls the
// producer. In kLossless mode (replay as fast as possible) publish() waits
// until the consumer has taken the previous value, so every value is seen
// and results do not depend on thread timing.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <utility>

namespace toonface::daemon {

enum class Handoff { kOverwrite, kLossless };

// Thread-safe: one producer and one consumer (more work, but the counters
// then mean less).
template <typename T>
class LatestSlot {
 public:
  explicit LatestSlot(Handoff mode) : mode_(mode) {}

  // Returns false (and drops the value) when the slot is closed.
  bool publish(T value) {
    std::unique_lock lock(mutex_);
    if (mode_ == Handoff::kLossless) {
      consumed_.wait(lock, [&] { return !value_.has_value() || closed_; });
    }
    if (closed_) return false;
    if (value_.has_value()) ++dropped_;
    value_ = std::move(value);
    ++published_;
    lock.unlock();
    available_.notify_one();
    return true;
  }

  // The newest value if there is one; never waits.
  std::optional<T> try_take() {
    std::unique_lock lock(mutex_);
    return take_locked(lock);
  }

  // Waits until a value arrives or the slot is closed and empty (nullopt).
  std::optional<T> take() {
    std::unique_lock lock(mutex_);
    available_.wait(lock, [&] { return value_.has_value() || closed_; });
    return take_locked(lock);
  }

  // As take(), but gives up after `timeout` (nullopt).
  template <typename Rep, typename Period>
  std::optional<T> take_for(std::chrono::duration<Rep, Period> timeout) {
    std::unique_lock lock(mutex_);
    available_.wait_for(lock, timeout, [&] { return value_.has_value() || closed_; });
    return take_locked(lock);
  }

  // After close(), publish() refuses values; a value already in the slot
  // can still be taken. Wakes every waiter.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    available_.notify_all();
    consumed_.notify_all();
  }

  bool closed_and_empty() const {
    std::lock_guard lock(mutex_);
    return closed_ && !value_.has_value();
  }

  std::uint64_t published() const {
    std::lock_guard lock(mutex_);
    return published_;
  }
  // Values replaced before anyone took them (kOverwrite only).
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  std::optional<T> take_locked(std::unique_lock<std::mutex>& lock) {
    if (!value_.has_value()) return std::nullopt;
    std::optional<T> out = std::move(value_);
    value_.reset();
    lock.unlock();
    consumed_.notify_one();
    return out;
  }

  const Handoff mode_;
  mutable std::mutex mutex_;
  std::condition_variable available_;
  std::condition_variable consumed_;
  std::optional<T> value_;
  bool closed_ = false;
  std::uint64_t published_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace toonface::daemon
