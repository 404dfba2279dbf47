// What the operator is told about the link: each state reached from what the link saw, in order,
// and the line naming why.
#include <gtest/gtest.h>

#include "operator_station/link/robot_link_monitor.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

struct Session {
  RobotLinkMonitor monitor{"sim", 7, 0};
  PeerClock robot_clock{"robot"};
  RejectCounts wrench_rejects;
  RejectCounts status_rejects;
  bool holding = true;
  std::uint32_t matched = 1;
  std::uint32_t refused = 0;
  const WireVersionRefusal* refused_robot = nullptr;

  RobotLinkObservation seen(TimeNs now) const {
    RobotLinkObservation s;
    s.now = now;
    s.matched_robots = matched;
    s.holding_control = holding;
    s.control_holder = holding ? "" : "other_station";
    s.wrench_rejects = &wrench_rejects;
    s.status_rejects = &status_rejects;
    s.robot_clock = &robot_clock;
    s.refused_robots = refused;
    s.refused_robot = refused_robot;
    return s;
  }
  /// Runs from..to at 1 kHz arrivals (accepted or not), polling at 10 Hz; the state at the end.
  RobotLinkState run(TimeNs from, TimeNs to, bool arrivals, bool accepted) {
    for (TimeNs t = from; t < to; t += kMs) {
      if (arrivals) monitor.onArrival(t, accepted);
      if (t % (100 * kMs) == 0) monitor.poll(seen(t));
    }
    return monitor.poll(seen(to));
  }
  void synchronise(TimeNs from, TimeNs to) {
    for (TimeNs t1 = from; t1 < to; t1 += 2500'000) {
      robot_clock.onExchange({t1, t1 + 100'000 + 42, t1 + 400'000 + 42, t1 + 500'000});
    }
  }
};

TEST(RobotLinkMonitor, EachStateFollowsFromWhatTheLinkSaw) {
  Session s;
  s.matched = 0;
  EXPECT_EQ(s.run(0, 1000 * kMs, false, false), RobotLinkState::kConnecting);
  EXPECT_EQ(s.run(1000 * kMs, 2500 * kMs, false, false), RobotLinkState::kUnreachable);
  EXPECT_NE(s.monitor.line(s.seen(2500 * kMs)).find("no robot_server matched on DDS domain 7"),
            std::string::npos);
  s.matched = 1;
  // Samples accepted (by arrival: no estimate yet): up, for the first seconds.
  EXPECT_EQ(s.run(2500 * kMs, 4000 * kMs, true, true), RobotLinkState::kUp);
  // Every sample rejected for more than a second.
  s.wrench_rejects.count[static_cast<std::size_t>(RejectReason::kFuture)] = 1500;
  EXPECT_EQ(s.run(4000 * kMs, 4900 * kMs, true, false), RobotLinkState::kUp);
  EXPECT_EQ(s.run(4900 * kMs, 5200 * kMs, true, false), RobotLinkState::kAllRejected);
  const std::string rejected = s.monitor.line(s.seen(5200 * kMs));
  EXPECT_NE(rejected.find("wrench: 1500 future"), std::string::npos) << rejected;
  EXPECT_NE(rejected.find("forces faded"), std::string::npos) << rejected;
  // Accepted again, but still no clock estimate more than 5 s after the first acceptance.
  EXPECT_EQ(s.run(5200 * kMs, 7000 * kMs, true, true), RobotLinkState::kUp);
  EXPECT_EQ(s.run(7000 * kMs, 8000 * kMs, true, true), RobotLinkState::kClockUnreconciled);
  // The estimate arrives: up, and the line gives the offset.
  s.synchronise(8000 * kMs, 8500 * kMs);
  ASSERT_TRUE(s.robot_clock.synchronized());
  EXPECT_EQ(s.run(8500 * kMs, 9000 * kMs, true, true), RobotLinkState::kUp);
  EXPECT_NE(s.monitor.line(s.seen(9000 * kMs)).find("offset +0.000000 s"), std::string::npos)
      << s.monitor.line(s.seen(9000 * kMs));
  // Control taken by another station for more than 2 s.
  s.holding = false;
  EXPECT_EQ(s.run(9000 * kMs, 10500 * kMs, true, true), RobotLinkState::kUp);
  EXPECT_EQ(s.run(10500 * kMs, 11500 * kMs, true, true), RobotLinkState::kNoControl);
  EXPECT_NE(s.monitor.line(s.seen(11500 * kMs)).find("held by 'other_station'"), std::string::npos);
  s.holding = true;
  EXPECT_EQ(s.run(11500 * kMs, 11600 * kMs, true, true), RobotLinkState::kUp);
  // The robot goes silent (server stopped, path cut) while still matched.
  EXPECT_EQ(s.run(11600 * kMs, 12500 * kMs, false, false), RobotLinkState::kUp);
  EXPECT_EQ(s.run(12500 * kMs, 12700 * kMs, false, false), RobotLinkState::kUnreachable);
  EXPECT_NE(s.monitor.line(s.seen(12700 * kMs)).find("silent"), std::string::npos);
}

TEST(RobotLinkMonitor, OnlyARobotOfAnotherWireVersionThereIsRefusedAndNamed) {
  Session s;
  s.matched = 0;
  Guid participant;
  participant.v[3] = 0x5e;
  const std::optional<WireVersionRefusal> old =
      wireVersionRefusal("sim", "tether/sim/wrench", participant, true);
  ASSERT_TRUE(old.has_value());
  s.refused = 1;
  s.refused_robot = &*old;
  // Known at once: no grace as for discovery.
  EXPECT_EQ(s.monitor.poll(s.seen(100 * kMs)), RobotLinkState::kWireVersionRefused);
  EXPECT_EQ(
      s.monitor.line(s.seen(100 * kMs)),
      "robot 'sim' speaks Tether wire version 1: refused, nothing read from it (participant " +
          participant.str() +
          ", writes tether/sim/wrench); upgrade it to wire version 4; forces faded");
  EXPECT_STREQ(robotLinkStateName(s.monitor.state()), "wire_version_refused");
  // Its status (same name and type in both versions) arrives and is accepted: still refused.
  EXPECT_EQ(s.run(100 * kMs, 200 * kMs, true, true), RobotLinkState::kWireVersionRefused);
  // Without the refusal's details, the version is still said.
  s.refused_robot = nullptr;
  EXPECT_NE(s.monitor.line(s.seen(200 * kMs)).find("another Tether wire version than 4: refused"),
            std::string::npos);
  // A current robot_server matched as well: the usual states (up: its samples arrive).
  s.matched = 1;
  EXPECT_EQ(s.run(200 * kMs, 300 * kMs, true, true), RobotLinkState::kUp);
  // It stops and unmatches while the old one stays: refused again.
  s.matched = 0;
  EXPECT_EQ(s.run(300 * kMs, 400 * kMs, true, true), RobotLinkState::kWireVersionRefused);
  // The old one leaves too, and nothing arrives any more.
  s.refused = 0;
  EXPECT_EQ(s.run(400 * kMs, 2000 * kMs, false, false), RobotLinkState::kUnreachable);
}

}  // namespace
}  // namespace tether
