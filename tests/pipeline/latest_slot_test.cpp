#include "daemon/latest_slot.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

namespace toonface::daemon {
namespace {

TEST(LatestSlot, OverwriteKeepsNewestAndCountsDrops) {
  LatestSlot<int> slot(Handoff::kOverwrite);
  EXPECT_TRUE(slot.publish(1));
  EXPECT_TRUE(slot.publish(2));
  EXPECT_TRUE(slot.publish(3));
  EXPECT_EQ(slot.try_take(), 3);
  EXPECT_EQ(slot.try_take(), std::nullopt);
  EXPECT_EQ(slot.dropped(), 2u);
  EXPECT_EQ(slot.published(), 3u);
}

TEST(LatestSlot, LosslessDeliversEveryValueInOrder) {
  LatestSlot<int> slot(Handoff::kLossless);
  constexpr int kCount = 2000;
  std::thread producer([&] {
    for (int i = 0; i < kCount; ++i) slot.publish(i);
    slot.close();
  });
  int expected = 0;
  while (auto v = slot.take()) {
    EXPECT_EQ(*v, expected);
    ++expected;
  }
  producer.join();
  EXPECT_EQ(expected, kCount);
  EXPECT_EQ(slot.dropped(), 0u);
}

// The blocked call runs in a thread that says when it is about to block;
// 50 ms later it must still be blocked (a take() or publish() that returned
// at once would show here), and close() must then free it.
TEST(LatestSlot, CloseWakesAWaitingConsumerAndRefusesValues) {
  LatestSlot<int> slot(Handoff::kOverwrite);
  std::atomic<bool> taking{false}, returned{false};
  std::optional<int> taken = 0;
  std::thread consumer([&] {
    taking = true;
    taken = slot.take();
    returned = true;
  });
  while (!taking) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(returned) << "take() on an empty open slot returned without a value";
  slot.close();
  consumer.join();
  EXPECT_EQ(taken, std::nullopt);
  EXPECT_FALSE(slot.publish(5));
  EXPECT_TRUE(slot.closed_and_empty());
}

TEST(LatestSlot, CloseWakesABlockedLosslessProducer) {
  LatestSlot<int> slot(Handoff::kLossless);
  ASSERT_TRUE(slot.publish(1));
  std::atomic<bool> publishing{false}, returned{false};
  std::thread producer([&] {
    publishing = true;
    EXPECT_FALSE(slot.publish(2));
    returned = true;
  });
  while (!publishing) std::this_thread::yield();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(returned) << "a lossless publish() into a full slot did not wait";
  slot.close();
  producer.join();
  EXPECT_EQ(slot.try_take(), 1);
}

}  // namespace
}  // namespace toonface::daemon
