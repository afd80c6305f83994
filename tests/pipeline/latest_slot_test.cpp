#include "daemon/latest_slot.hpp"

#include <gtest/gtest.h>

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

TEST(LatestSlot, CloseWakesAWaitingConsumerAndRefusesValues) {
  LatestSlot<int> slot(Handoff::kOverwrite);
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    slot.close();
  });
  EXPECT_EQ(slot.take(), std::nullopt);
  closer.join();
  EXPECT_FALSE(slot.publish(5));
  EXPECT_TRUE(slot.closed_and_empty());
}

TEST(LatestSlot, CloseWakesABlockedLosslessProducer) {
  LatestSlot<int> slot(Handoff::kLossless);
  ASSERT_TRUE(slot.publish(1));
  std::thread producer([&] { EXPECT_FALSE(slot.publish(2)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  slot.close();
  producer.join();
  EXPECT_EQ(slot.try_take(), 1);
}

}  // namespace
}  // namespace toonface::daemon
