#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

#include "daemon/io/frame.hpp"

namespace toonface::io {
namespace {

TEST(FramePool, HandsOutEveryBufferThenRefuses) {
  FramePool pool(3, 100);
  EXPECT_EQ(pool.buffer_count(), 3);
  EXPECT_EQ(pool.buffer_bytes(), 100u);
  std::vector<FrameLease> leases;
  for (int i = 0; i < 3; ++i) {
    auto lease = pool.acquire();
    ASSERT_TRUE(lease.has_value()) << "buffer " << i;
    EXPECT_TRUE(lease->valid());
    EXPECT_EQ(lease->size_bytes(), 100u);
    leases.push_back(std::move(*lease));
  }
  EXPECT_EQ(pool.free_count(), 0);
  EXPECT_FALSE(pool.acquire().has_value());
  // Distinct buffers: writing one must not show through another.
  for (std::size_t i = 0; i < leases.size(); ++i)
    leases[i].data()[0] = static_cast<std::uint8_t>(i + 1);
  for (std::size_t i = 0; i < leases.size(); ++i) EXPECT_EQ(leases[i].data()[0], i + 1);
}

TEST(FramePool, DestroyedLeaseReturnsItsBuffer) {
  FramePool pool(1, 16);
  {
    auto lease = pool.acquire();
    ASSERT_TRUE(lease);
    EXPECT_EQ(pool.free_count(), 0);
  }
  EXPECT_EQ(pool.free_count(), 1);
  EXPECT_TRUE(pool.acquire().has_value());
}

TEST(FramePool, MoveTransfersOwnershipWithoutReturning) {
  FramePool pool(2, 8);
  auto first = pool.acquire();
  ASSERT_TRUE(first);
  std::uint8_t* data = first->data();
  FrameLease moved(std::move(*first));
  EXPECT_FALSE(first->valid());
  EXPECT_EQ(first->data(), nullptr);
  EXPECT_TRUE(moved.valid());
  EXPECT_EQ(moved.data(), data);
  EXPECT_EQ(pool.free_count(), 1);  // moving must not release

  auto second = pool.acquire();
  ASSERT_TRUE(second);
  EXPECT_EQ(pool.free_count(), 0);
  // Move-assigning over a held lease returns the overwritten one.
  moved = std::move(*second);
  EXPECT_EQ(pool.free_count(), 1);
  EXPECT_TRUE(moved.valid());
  moved = FrameLease();
  EXPECT_EQ(pool.free_count(), 2);
}

TEST(FramePool, LeaseMayOutliveThePool) {
  std::optional<FrameLease> lease;
  {
    FramePool pool(1, 32);
    lease = pool.acquire();
    ASSERT_TRUE(lease);
  }
  lease->data()[31] = 7;  // storage still alive (ASan would flag otherwise)
  EXPECT_EQ(lease->data()[31], 7);
  lease.reset();
}

// No buffer is lent to two threads at once: each fills its lease with its
// own mark, yields, and finds the mark intact before giving it back.
TEST(FramePool, ConcurrentAcquireAndReleaseKeepsCount) {
  constexpr size_t kBytes = 64;
  FramePool pool(4, kBytes);
  std::atomic<int> acquired{0}, overwritten{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, mark = static_cast<std::uint8_t>(t + 1)] {
      for (int i = 0; i < 2000; ++i) {
        auto lease = pool.acquire();
        if (!lease) continue;
        ++acquired;
        std::fill_n(lease->data(), kBytes, mark);
        std::this_thread::yield();
        if (std::any_of(lease->data(), lease->data() + kBytes,
                        [mark](std::uint8_t b) { return b != mark; }))
          ++overwritten;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(pool.free_count(), 4);
  // Each thread holds at most one lease at a time, so none is ever refused.
  EXPECT_EQ(acquired.load(), 4 * 2000);
  EXPECT_EQ(overwritten.load(), 0) << "a buffer was lent to two threads at once";
}

// libswscale writes whole blocks of pixels past the last row's end (45
// bytes at most, measured): every buffer is aligned and has slack behind it,
// which this writes (AddressSanitizer, in scripts/test.sh, reports an
// overflow when the slack is missing).
TEST(FramePool, BuffersAreAlignedWithSlackForLibswscale) {
  for (std::size_t bytes : {std::size_t{12}, std::size_t{2 * 2 * 3}, std::size_t{18 * 18 * 3}}) {
    FramePool pool(2, bytes);
    auto lease = pool.acquire();
    ASSERT_TRUE(lease.has_value());
    EXPECT_EQ(lease->size_bytes(), bytes);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(lease->data()) % kFrameAlignmentBytes, 0u);
    std::uint8_t* end = lease->data() + bytes;
    for (std::size_t i = 0; i < kFramePaddingBytes; ++i) end[i] = 0xA5;
    EXPECT_EQ(end[kFramePaddingBytes - 1], 0xA5);
  }
  EXPECT_GE(kFramePaddingBytes, 64u);
}

// Rows of whole 16-pixel blocks: what libswscale writes per row.
TEST(FramePool, Bgr24RowsTakeWhole16PixelBlocks) {
  EXPECT_EQ(bgr24_stride_bytes(640), 640 * 3);
  EXPECT_EQ(bgr24_stride_bytes(1920), 1920 * 3);
  EXPECT_EQ(bgr24_stride_bytes(16), 48);
  EXPECT_EQ(bgr24_stride_bytes(18), 96);
  EXPECT_EQ(bgr24_stride_bytes(1), 48);
  EXPECT_EQ(bgr24_frame_bytes(18, 10), 960u);
}

}  // namespace
}  // namespace toonface::io
