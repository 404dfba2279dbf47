// Control authority over DDS: the robot side (ControlServer and its arbiter, in this process) and
// operators that request control and stream targets. A second operator's targets are rejected while
// the first holds control, and accepted after it releases, after its participant goes away, and
// after it crashes (its liveliness lease runs out). Domains 196-197.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>

#include "protocol/control_authority.hpp"
#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/peer.hpp"

namespace tether {
namespace {

constexpr double kMarkerB = 2.0;  // x_d[2] of operator B's targets (the peer's are 0.8)

struct Counts {
  std::atomic<std::uint64_t> accepted{0};
  std::atomic<std::uint64_t> rejected{0};
};

struct Robot {
  Robot(dds_domainid_t domain, Clock& clock)
      : participant(domain),
        topic(participant, "sim"),
        control(participant, "sim", authority, clock),
        reader(participant, topic, &events) {
    reader.onData([this](const tether_TeleopTarget& t, const dds_sample_info_t& info) {
      const bool ok = control.acceptTarget(reader, info);
      Counts& c = t.x_d[2] == kMarkerB ? b : a;
      (ok ? c.accepted : c.rejected).fetch_add(1);
    });
  }
  void pump() {
    StreamEvent e;
    while (events.poll(e)) control.onTargetEvent(reader, e);
    control.poll();
  }

  ControlAuthority authority;
  Participant participant;
  Topic<tether_TeleopTarget> topic;
  EventQueue events;
  ControlServer control;
  Counts a, b;
  Reader<tether_TeleopTarget> reader;  // last: deleted first, with its handler
};

struct Operator {
  Operator(dds_domainid_t domain, const std::string& id, double marker, Clock& clock)
      : participant(domain),
        topic(participant, "sim"),
        writer(participant, topic),
        control(participant, "sim", id, clock),
        marker_(marker) {}

  /// n targets at 1 kHz, pumping the robot between them.
  void send(int n, Robot& robot, SteadyClock& clock) {
    tether_TeleopTarget t{};
    const TimeNs start = clock.now();
    for (int k = 1; k <= n; ++k) {
      clock.sleepUntil(start + k * 1'000'000);
      test::senderTarget(++seq_, t);
      t.x_d[2] = marker_;
      t.stamp_ns = clock.now();
      writer.write(t);
      robot.pump();
    }
  }
  tether_ControlGrant grant() {
    tether_ControlGrant g{};
    control.latest(g);
    return g;
  }

  Participant participant;
  Topic<tether_TeleopTarget> topic;
  Writer<tether_TeleopTarget> writer;
  ControlClient control;
  double marker_;
  unsigned long long seq_ = 0;
};

/// Waits (pumping the robot) for done(), at most timeout_s.
template <typename F>
bool pumpUntil(Robot& robot, F done, double timeout_s = 10.0) {
  return test::waitFor(
      [&] {
        robot.pump();
        return done();
      },
      timeout_s);
}

/// Lets the last samples arrive and be counted.
void settle(Robot& robot, SteadyClock& clock) {
  const TimeNs end = clock.now() + 200'000'000;
  while (clock.now() < end) {
    robot.pump();
    clock.sleepUntil(clock.now() + 5'000'000);
  }
}

TEST(ControlLink, SecondOperatorIsRejectedUntilReleaseOrLinkLoss) {
  useTetherDdsConfig();
  SteadyClock clock;
  constexpr dds_domainid_t kDomain = 196;
  Robot robot(kDomain, clock);
  Operator a(kDomain, "op_a", 1.0, clock);
  auto b = std::make_unique<Operator>(kDomain, "op_b", kMarkerB, clock);
  ASSERT_TRUE(pumpUntil(
      robot,
      [&] {
        return a.writer.matchedReaders() > 0 && b->writer.matchedReaders() > 0 &&
               a.control.matchedServers() > 0 && b->control.matchedServers() > 0;
      },
      30.0));

  // A acquires and drives.
  a.control.acquire();
  ASSERT_TRUE(pumpUntil(robot, [&] { return a.control.holding(); }));
  a.send(300, robot, clock);
  settle(robot, clock);
  EXPECT_GE(robot.a.accepted.load(), 250u);
  EXPECT_EQ(robot.a.rejected.load(), 0u);

  // B asks while A holds: denied, and every target of B is rejected and counted.
  b->control.acquire();
  ASSERT_TRUE(pumpUntil(robot, [&] { return b->grant().denied_requests >= 1; }));
  EXPECT_FALSE(b->control.holding());
  EXPECT_STREQ(b->grant().holder, "op_a");
  b->send(300, robot, clock);
  settle(robot, clock);
  EXPECT_EQ(robot.b.accepted.load(), 0u);
  EXPECT_GE(robot.b.rejected.load(), 250u);
  EXPECT_EQ(robot.authority.state().rejected_targets, robot.b.rejected.load());
  EXPECT_EQ(robot.authority.state().accepted_targets, robot.a.accepted.load());

  // A releases; B acquires and now drives, while A's targets are rejected.
  a.control.release();
  ASSERT_TRUE(pumpUntil(robot, [&] { return !a.grant().held; }));
  EXPECT_EQ(a.grant().change, tether_CONTROL_CHANGE_RELEASED);
  b->control.acquire();
  ASSERT_TRUE(pumpUntil(robot, [&] { return b->control.holding(); }));
  EXPECT_FALSE(a.control.holding());
  const std::uint64_t a_accepted = robot.a.accepted.load();
  b->send(300, robot, clock);
  a.send(100, robot, clock);
  settle(robot, clock);
  EXPECT_GE(robot.b.accepted.load(), 250u);
  EXPECT_EQ(robot.a.accepted.load(), a_accepted);
  EXPECT_GE(robot.a.rejected.load(), 80u);

  // B's participant goes away (its target writer with it): link lost, control free; A takes over.
  b.reset();
  ASSERT_TRUE(pumpUntil(robot, [&] { return !robot.authority.state().held; }));
  EXPECT_EQ(robot.authority.state().change, ControlChange::kLinkLost);
  a.control.acquire();
  ASSERT_TRUE(pumpUntil(robot, [&] { return a.control.holding(); }));
  a.send(200, robot, clock);
  settle(robot, clock);
  EXPECT_GE(robot.a.accepted.load(), a_accepted + 150u);
}

TEST(ControlLink, ControlPassesOnWhenTheHolderCrashes) {
  useTetherDdsConfig();
  SteadyClock clock;
  constexpr dds_domainid_t kDomain = 197;
  Robot robot(kDomain, clock);
  Operator b(kDomain, "op_b", kMarkerB, clock);
  // The peer acquires as op_a, sends 1 s at 1 kHz, stays silent 1 s, then _exit()s without any
  // DDS clean-up: only its liveliness lease (250 ms) tells the robot.
  test::ChildProcess a({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain), "--seconds",
                        "1", "--pause", "1", "--exit", "crash", "--acquire", "op_a"});
  ASSERT_TRUE(pumpUntil(
      robot, [&] { return robot.authority.state().holder == "op_a"; }, 30.0));
  // B streams all along, asking for control every 50 ms.
  bool got_control = false;
  bool denied_while_a_held = false;
  const TimeNs end = clock.now() + 20 * kNsPerSecond;
  while (clock.now() < end && !got_control) {
    b.control.acquire();
    const bool a_held_before = robot.authority.state().holder == "op_a";
    b.send(50, robot, clock);
    const ControlState s = robot.authority.state();
    if (a_held_before && s.holder == "op_a") {
      // A held control over the whole batch: nothing of B was applied.
      ASSERT_EQ(robot.b.accepted.load(), 0u);
    }
    denied_while_a_held = denied_while_a_held || b.grant().denied_requests > 0;
    got_control = b.control.holding();
  }
  ASSERT_TRUE(got_control) << "B never got control after A crashed";
  EXPECT_TRUE(denied_while_a_held);
  EXPECT_FALSE(a.running()) << "B got control while A was still running";
  EXPECT_GT(robot.b.rejected.load(), 1000u);  // about 2 s of B's stream while A held control
  EXPECT_GE(robot.a.accepted.load(), 900u);
  const std::uint64_t before = robot.b.accepted.load();
  b.send(200, robot, clock);
  settle(robot, clock);
  EXPECT_GE(robot.b.accepted.load(), before + 150u);
}

}  // namespace
}  // namespace tether
