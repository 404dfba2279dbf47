// Two processes exchange TeleopTarget and WrenchFeedback over loopback: this process is the
// operator, tether_protocol_peer the robot echoing each target in a WrenchFeedback.
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "protocol/link_metrics.hpp"
#include "protocol/validation.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/peer.hpp"

namespace tether {
namespace {

constexpr dds_domainid_t kDomain = 171;

struct Received {
  tether_WrenchFeedback fb;
  TimeNs at;
};

TEST(ProtocolTwoProcess, TargetsAreEchoedInWrenchFeedback) {
  useTetherDdsConfig();
  test::ChildProcess robot(
      {TETHER_PEER_EXE, "echo", "--domain", std::to_string(kDomain), "--seconds", "120"});
  SteadyClock clock;
  Participant participant(kDomain);
  Topic<tether_TeleopTarget> target_topic(participant, "sim");
  Topic<tether_WrenchFeedback> wrench_topic(participant, "sim");
  EXPECT_EQ(target_topic.name(), "tether/sim/target_v4");
  Writer<tether_TeleopTarget> targets(participant, target_topic);
  Reader<tether_WrenchFeedback> wrenches(participant, wrench_topic);

  std::mutex mutex;
  std::vector<Received> received;
  received.reserve(10'000);
  ReceiveThread receive(participant);
  receive.add(wrenches, [&](const tether_WrenchFeedback& fb, const dds_sample_info_t&) {
    std::lock_guard lock(mutex);
    received.push_back({fb, clock.now()});
  });
  receive.start();

  ASSERT_TRUE(test::waitFor(
      [&] { return targets.matchedReaders() > 0 && wrenches.matchedWriters() > 0; }, 30.0))
      << "the peer was not discovered within 30 s";

  constexpr int kCount = 2000;
  std::vector<TimeNs> stamps(kCount + 1, 0);
  const TimeNs start = clock.now();
  tether_TeleopTarget t{};
  for (int k = 1; k <= kCount; ++k) {
    clock.sleepUntil(start + k * 1'000'000);
    test::senderTarget(static_cast<unsigned long long>(k), t);
    t.stamp_ns = clock.now();
    stamps[static_cast<std::size_t>(k)] = t.stamp_ns;
    targets.write(t);
  }
  test::waitFor(
      [&] {
        std::lock_guard lock(mutex);
        return !received.empty() && received.back().fb.applied_target_seq == kCount;
      },
      5.0);
  receive.stop();

  ASSERT_GE(received.size(), static_cast<std::size_t>(kCount / 2)) << "most targets must come back";
  WrenchValidator validator("wrench", WrenchLimits{},
                            FreshnessLimits{10 * kNsPerSecond, kNsPerSecond});
  LinkMetrics metrics;
  std::uint64_t previous_echo = 0;
  for (const Received& r : received) {
    const tether_WrenchFeedback& fb = r.fb;
    ASSERT_GE(fb.applied_target_seq, 1u);
    ASSERT_LE(fb.applied_target_seq, static_cast<std::uint64_t>(kCount));
    EXPECT_GT(fb.applied_target_seq, previous_echo);  // one writer, in order
    previous_echo = fb.applied_target_seq;
    // The echo carries exactly the stamp this process sent with that sequence number ...
    EXPECT_EQ(fb.applied_target_stamp_ns, stamps[fb.applied_target_seq]);
    // ... and a wrench computed from exactly the target sent (every double crossed the wire twice).
    test::senderTarget(fb.applied_target_seq, t);
    tether_WrenchFeedback expected{};
    test::echoWrench(t, expected);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(fb.force_world[i], expected.force_world[i]);
      EXPECT_EQ(fb.torque_world[i], expected.torque_world[i]);
    }
    // Causality on the one clock both processes share.
    EXPECT_GE(fb.applied_target_received_ns, fb.applied_target_stamp_ns);
    EXPECT_GE(fb.stamp_ns, fb.applied_target_received_ns);
    EXPECT_GE(r.at, fb.stamp_ns);
    EXPECT_TRUE(validator.accept(fb, r.at));
    metrics.onSample(fb.seq, fb.stamp_ns, r.at);
    metrics.onRoundTrip(r.at - fb.applied_target_stamp_ns);
  }
  metrics.update(received.back().at + kNsPerSecond);
  const LinkStatsSnapshot& s = metrics.snapshot();
  EXPECT_EQ(s.received, received.size());
  EXPECT_EQ(s.duplicates, 0u);
  EXPECT_EQ(s.received + s.lost, received.back().fb.seq - received.front().fb.seq + 1);
  EXPECT_GT(s.rtt_mean_s, 0.0);
  EXPECT_EQ(validator.accepted(), received.size());
  robot.terminate();
  EXPECT_EQ(robot.wait(20.0), 0) << "the echo peer must shut down cleanly on SIGTERM";
  std::printf("two-process: %zu of %d echoed; feedback link: %s\n", received.size(), kCount,
              s.format().c_str());
}

}  // namespace
}  // namespace tether
