// The operator station next to a robot of wire version 1 on DDS domain 208 (in this process: the
// current types registered under the version-1 topic names; what matters is the name). Its wrench
// is never read, its status (the same in both versions) is, and the station says "refused".
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "common/clock.hpp"
#include "operator_station/link/dds_operator_link.hpp"
#include "protocol/dds.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr int kDomain = 208;
constexpr const char* kRobot = "wvop";

/// A robot_server of wire version 1: wrench out on tether/<robot>/wrench, targets in on
/// tether/<robot>/target, status out on tether/<robot>/status.
class OldRobot {
 public:
  OldRobot()
      : participant_(kDomain),
        wrench_topic_(participant_, std::string("tether/") + kRobot + "/wrench",
                      defaultQos(Stream::kWrench)),
        target_topic_(participant_, std::string("tether/") + kRobot + "/target",
                      defaultQos(Stream::kTarget)),
        status_topic_(participant_, kRobot),
        wrench_writer_(participant_, wrench_topic_),
        status_writer_(participant_, status_topic_),
        target_reader_(participant_, target_topic_) {}

  void publish(TimeNs now) {
    tether_WrenchFeedback w{};
    w.seq = ++seq_;
    w.stamp_ns = now;
    wrench_writer_.write(w);
    tether_RobotStatus s{};
    s.seq = seq_;
    s.stamp_ns = now;
    s.mode = tether_ROBOT_MODE_RUNNING;
    s.base_pose_world.orientation[0] = 1.0;
    s.ee_pose_world.orientation[0] = 1.0;
    status_writer_.write(s);
  }
  Guid guid() const { return participantGuid(participant_); }

 private:
  Participant participant_;
  Topic<tether_WrenchFeedback> wrench_topic_;
  Topic<tether_TeleopTarget> target_topic_;
  Topic<tether_RobotStatus> status_topic_;
  Writer<tether_WrenchFeedback> wrench_writer_;
  Writer<tether_RobotStatus> status_writer_;
  Reader<tether_TeleopTarget> target_reader_;
  std::uint64_t seq_ = 0;
};

TEST(DdsOperatorLinkWireVersion, AnOldRobotIsRefusedNamedAndNeverRead) {
  test::LogCapture log;
  SteadyClock clock;
  DdsOperatorLink link(clock, {kDomain, kRobot, LinkImpairment{}, SecurityOptions{}});
  auto robot = std::make_unique<OldRobot>();
  const Guid robot_guid = robot->guid();
  std::uint64_t wrenches = 0;
  const auto tick = [&] {
    robot->publish(clock.now());
    TargetCommand target;
    target.seq = 1;
    target.stamp_ns = clock.now();
    link.publishTarget(target);
    WrenchSample w;
    RobotPoseSample pose;
    if (link.takeWrench(w)) ++wrenches;
    link.takeRobotPose(pose);  // watches the link at 10 Hz
    clock.sleepUntil(clock.now() + 10'000'000);
  };
  const TimeNs end = clock.now() + 5 * kNsPerSecond;
  while (link.linkState() != RobotLinkState::kWireVersionRefused && clock.now() < end) tick();
  ASSERT_EQ(link.linkState(), RobotLinkState::kWireVersionRefused) << link.linkStatusLine();
  // Half a second more of its samples: still refused, no wrench read.
  for (int i = 0; i < 50; ++i) tick();
  EXPECT_EQ(link.linkState(), RobotLinkState::kWireVersionRefused) << link.linkStatusLine();
  EXPECT_FALSE(link.linkUp());
  EXPECT_EQ(wrenches, 0u);
  EXPECT_EQ(link.wrenchRejects().total(), 0u);
  EXPECT_EQ(link.matchedRobots(), 0u);

  const std::string line = link.linkStatusLine();
  EXPECT_EQ(line.rfind("robot 'wvop' speaks Tether wire version 1: refused", 0), 0u) << line;
  EXPECT_NE(line.find(robot_guid.str()), std::string::npos) << line;
  EXPECT_NE(line.find("upgrade it to wire version 4"), std::string::npos) << line;
  const bool names_topic = line.find("writes tether/wvop/wrench") != std::string::npos ||
                           line.find("reads tether/wvop/target") != std::string::npos;
  EXPECT_TRUE(names_topic) << line;
  // Said once per topic by the watch, once by the link's state change.
  const std::vector<std::string> refused = log.linesWith(
      "operator_station: refused a robot_server speaking Tether wire version 1 (participant " +
          robot_guid.str(),
      spdlog::level::err);
  ASSERT_EQ(refused.size(), 2u);
  EXPECT_NE(refused[0].find("without the passivity energy fields, the rotational passivity energy "
                            "fields and the base command): upgrade it to wire version 4"),
            std::string::npos)
      << refused[0];
  EXPECT_EQ(log.linesWith("operator_station: robot 'wvop' speaks Tether wire version 1: refused",
                          spdlog::level::warn)
                .size(),
            1u);
  EXPECT_EQ(link.wireVersionWatch().count(), 2u);
  EXPECT_EQ(link.wireVersionWatch().present(WirePeer::kRobotServer), 2u);

  // The old robot goes: unreachable once its last status is older than a second.
  robot.reset();
  const TimeNs gone_by = clock.now() + 5 * kNsPerSecond;
  RobotPoseSample pose;
  while (link.linkState() != RobotLinkState::kUnreachable && clock.now() < gone_by) {
    link.takeRobotPose(pose);
    clock.sleepUntil(clock.now() + 10'000'000);
  }
  EXPECT_EQ(link.linkState(), RobotLinkState::kUnreachable) << link.linkStatusLine();
  EXPECT_EQ(link.wireVersionWatch().present(WirePeer::kRobotServer), 0u);
}

}  // namespace
}  // namespace tether
