// The link emulator between two DDS domains delivers each direction with its configured delay.
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>
#include <vector>

#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/peer.hpp"

namespace tether {
namespace {

constexpr dds_domainid_t kOperatorDomain = 173;
constexpr dds_domainid_t kRobotDomain = 174;
constexpr TimeNs kMs = 1'000'000;

double median(std::vector<TimeNs> v) {
  std::sort(v.begin(), v.end());
  return static_cast<double>(v[v.size() / 2]);
}

TEST(ProtocolLinkEmulator, DeliversEachDirectionWithItsDelay) {
  useTetherDdsConfig();
  test::ChildProcess emulator({TETHER_LINK_EMULATOR_EXE, "--operator-domain",
                               std::to_string(kOperatorDomain), "--robot-domain",
                               std::to_string(kRobotDomain), "--impair-up", "delay=40ms",
                               "--impair-down", "delay=15ms,jitter=5ms,reorder=off,seed=3",
                               "--stats-interval", "0", "--seconds", "120", "--log-level", "warn"});
  SteadyClock clock;
  Participant op(kOperatorDomain);
  Participant rb(kRobotDomain);
  Topic<tether_TeleopTarget> op_targets_topic(op, "sim");
  Topic<tether_TeleopTarget> rb_targets_topic(rb, "sim");
  Topic<tether_WrenchFeedback> op_wrench_topic(op, "sim");
  Topic<tether_WrenchFeedback> rb_wrench_topic(rb, "sim");
  Writer<tether_TeleopTarget> target_out(op, op_targets_topic);
  Reader<tether_TeleopTarget> target_in(rb, rb_targets_topic);
  Writer<tether_WrenchFeedback> wrench_out(rb, rb_wrench_topic);
  Reader<tether_WrenchFeedback> wrench_in(op, op_wrench_topic);

  std::mutex mutex;
  std::vector<TimeNs> up, down;
  std::vector<std::uint64_t> down_order;
  up.reserve(4000);
  down.reserve(4000);
  bool content_ok = true;
  ReceiveThread robot_rx(rb);
  robot_rx.add(target_in, [&](const tether_TeleopTarget& t, const dds_sample_info_t&) {
    const TimeNs now = clock.now();
    tether_TeleopTarget expected;
    test::senderTarget(t.seq, expected);
    std::lock_guard lock(mutex);
    content_ok = content_ok && t.x_d[0] == expected.x_d[0] && t.x_d[1] == expected.x_d[1];
    up.push_back(now - t.stamp_ns);
  });
  ReceiveThread operator_rx(op);
  operator_rx.add(wrench_in, [&](const tether_WrenchFeedback& fb, const dds_sample_info_t&) {
    const TimeNs now = clock.now();
    std::lock_guard lock(mutex);
    down.push_back(now - fb.stamp_ns);
    down_order.push_back(fb.seq);
  });
  robot_rx.start();
  operator_rx.start();

  ASSERT_TRUE(test::waitFor(
      [&] {
        return target_out.matchedReaders() > 0 && target_in.matchedWriters() > 0 &&
               wrench_out.matchedReaders() > 0 && wrench_in.matchedWriters() > 0;
      },
      30.0))
      << "the link emulator was not discovered in both domains within 30 s";

  constexpr int kCount = 1500;
  const TimeNs start = clock.now();
  tether_TeleopTarget t{};
  tether_WrenchFeedback fb{};
  for (int k = 1; k <= kCount; ++k) {
    clock.sleepUntil(start + k * kMs);
    test::senderTarget(static_cast<unsigned long long>(k), t);
    t.stamp_ns = clock.now();
    target_out.write(t);
    fb.seq = static_cast<unsigned long long>(k);
    fb.stamp_ns = clock.now();
    wrench_out.write(fb);
  }
  clock.sleepUntil(clock.now() + 500 * kMs);  // everything in flight has arrived
  robot_rx.stop();
  operator_rx.stop();

  std::lock_guard lock(mutex);
  ASSERT_GE(up.size(), static_cast<std::size_t>(kCount / 5));
  ASSERT_GE(down.size(), static_cast<std::size_t>(kCount / 5));
  EXPECT_TRUE(content_ok);
  // Never earlier than the configured delay (the relay holds each sample at least that long) ...
  EXPECT_GE(*std::min_element(up.begin(), up.end()), 40 * kMs);
  EXPECT_GE(*std::min_element(down.begin(), down.end()), 10 * kMs);  // 15 ms - 5 ms jitter
  // ... and, typically, not much later: generous bounds for a loaded machine.
  EXPECT_LT(median(up), 40.0 * kMs + 25.0 * kMs);
  EXPECT_LT(median(down), 20.0 * kMs + 25.0 * kMs);
  // reorder=off: the down direction keeps the order in spite of the jitter.
  EXPECT_TRUE(std::is_sorted(down_order.begin(), down_order.end()));
  emulator.terminate();
  EXPECT_EQ(emulator.wait(20.0), 0) << "the link emulator must shut down cleanly on SIGTERM";
  std::printf("link emulator: up %zu samples, median %.2f ms; down %zu samples, median %.2f ms\n",
              up.size(), median(up) * 1e-6, down.size(), median(down) * 1e-6);
}

}  // namespace
}  // namespace tether
