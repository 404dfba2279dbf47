#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/spsc_queue.hpp"

namespace tether {
namespace {

TEST(SpscQueue, BoundedFifo) {
  SpscQueue<int> queue(3);
  EXPECT_EQ(queue.capacity(), 3u);
  EXPECT_EQ(queue.front(), nullptr);
  EXPECT_TRUE(queue.tryPush(1));
  EXPECT_TRUE(queue.tryPush(2));
  EXPECT_TRUE(queue.tryPush(3));
  EXPECT_FALSE(queue.tryPush(4));  // full: refused, not overwritten
  EXPECT_EQ(queue.size(), 3u);
  int out = 0;
  EXPECT_TRUE(queue.tryPop(out));
  EXPECT_EQ(out, 1);
  EXPECT_TRUE(queue.tryPush(5));  // wraps around
  for (int expected : {2, 3, 5}) {
    ASSERT_TRUE(queue.tryPop(out));
    EXPECT_EQ(out, expected);
  }
  EXPECT_FALSE(queue.tryPop(out));
  EXPECT_EQ(queue.size(), 0u);
  EXPECT_THROW(SpscQueue<int>(0), std::invalid_argument);
}

TEST(SpscQueue, InPlaceSlotsKeepTheirStorage) {
  SpscQueue<std::vector<double>> queue(2, std::vector<double>(8, 0.0));
  std::vector<double>* slot = queue.beginPush();
  ASSERT_NE(slot, nullptr);
  const double* storage = slot->data();
  (*slot)[7] = 42.0;
  queue.commitPush();
  ASSERT_NE(queue.front(), nullptr);
  EXPECT_EQ(queue.front()->data(), storage);
  EXPECT_EQ((*queue.front())[7], 42.0);
}

TEST(SpscQueue, TwoThreadsTransferEveryItemInOrder) {
  SpscQueue<std::uint64_t> queue(64);
  constexpr std::uint64_t kItems = 1'000'000;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kItems;) {
      if (queue.tryPush(i)) ++i;
    }
  });
  std::uint64_t expected = 1, sum = 0, out = 0;
  while (expected <= kItems) {
    if (!queue.tryPop(out)) continue;
    ASSERT_EQ(out, expected);
    sum += out;
    ++expected;
  }
  producer.join();
  EXPECT_EQ(sum, kItems * (kItems + 1) / 2);
}

}  // namespace
}  // namespace tether
