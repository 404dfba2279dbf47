#include <array>
#include <cstdint>
#include <thread>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "common/triple_buffer.hpp"

namespace tether {
namespace {

struct Stamped {
  std::uint64_t sequence = 0;
  std::array<std::uint64_t, 61> payload{};  // every element equals sequence in a whole value
};

TEST(TripleBuffer, ReaderSeesTheNewestValueOnce) {
  TripleBuffer<int> buffer(-1);
  EXPECT_FALSE(buffer.hasValue());
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.read(), -1);
  buffer.write(1);
  buffer.write(2);
  buffer.write(3);
  EXPECT_TRUE(buffer.hasValue());
  EXPECT_TRUE(buffer.update());
  EXPECT_EQ(buffer.read(), 3);  // latest wins; 1 and 2 are gone
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.read(), 3);  // holds until something newer
  buffer.write(4);
  EXPECT_EQ(buffer.latest(), 4);
}

TEST(TripleBuffer, SlotsAreReusedInPlace) {
  TripleBuffer<Eigen::VectorXd> buffer(Eigen::VectorXd::Zero(1000));
  // The three slots' storage: the writer's, the reader's, and after one publish the writer's new
  // one.
  const double* slots[3];
  slots[0] = buffer.writeSlot().data();
  slots[1] = buffer.read().data();
  buffer.publish();
  slots[2] = buffer.writeSlot().data();
  ASSERT_TRUE(slots[0] != slots[1] && slots[1] != slots[2] && slots[0] != slots[2]);
  for (int i = 0; i < 1000; ++i) {
    Eigen::VectorXd& slot = buffer.writeSlot();
    slot.setConstant(i);
    ASSERT_TRUE(slot.data() == slots[0] || slot.data() == slots[1] || slot.data() == slots[2]);
    buffer.publish();
    if (i % 3 == 0) {
      const Eigen::VectorXd& read = buffer.latest();
      ASSERT_TRUE(read.data() == slots[0] || read.data() == slots[1] || read.data() == slots[2]);
      ASSERT_EQ(read(999), i);
    }
  }
}

TEST(TripleBuffer, NoTornReadsUnderTwoThreads) {
  TripleBuffer<Stamped> buffer;
  constexpr std::uint64_t kWrites = 300'000;
  std::thread writer([&] {
    for (std::uint64_t k = 1; k <= kWrites; ++k) {
      Stamped& slot = buffer.writeSlot();
      slot.sequence = k;
      slot.payload.fill(k);
      buffer.publish();
    }
  });
  std::uint64_t last_seen = 0, reads = 0, torn = 0, backwards = 0;
  while (last_seen < kWrites) {
    if (!buffer.update()) continue;
    const Stamped& value = buffer.read();
    for (std::uint64_t element : value.payload) torn += (element != value.sequence);
    backwards += (value.sequence <= last_seen);
    last_seen = value.sequence;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);  // each update() gives a strictly newer value
  EXPECT_GT(reads, 0u);
  EXPECT_EQ(last_seen, kWrites);
}

}  // namespace
}  // namespace tether
