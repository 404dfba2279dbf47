// The bridge's view of the robot shows no sample whose content is malformed: a target with a NaN
// x_d, a wrench with an infinite force, a status with a NaN rate (what a wrong or hostile peer may
// write) are counted, said once per stream and not published (a NaN would be JSON's null where the
// channel's schema has a number); the good samples around them are. This test writes them on DDS
// domain 213 (loopback) and reads the hub's counts. Label unit.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bridge/channel_hub.hpp"
#include "bridge/robot_view.hpp"
#include "protocol/dds.hpp"
#include "protocol/streams.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr int kDomain = 213;

const RobotSetup& quadruped() {
  static const RobotSetup robot = loadRobotSetup("deploy/robots/quadruped_manipulator.urdf", "");
  return robot;
}

tether_TeleopTarget goodTarget(std::uint64_t seq) {
  tether_TeleopTarget t{};
  t.seq = seq;
  t.stamp_ns = 1;
  t.frame = tether_FRAME_WORLD;
  t.clutch_engaged = true;
  t.x_d[0] = 0.7;
  t.x_d[2] = 0.9;
  t.orientation_d[0] = 1.0;
  return t;
}

tether_RobotStatus goodStatus(std::uint64_t seq) {
  tether_RobotStatus s{};
  s.seq = seq;
  s.stamp_ns = 1;
  s.mode = tether_ROBOT_MODE_RUNNING;
  s.controller_mode = tether_CONTROLLER_AUGMENTED;
  s.ee_pose_world.orientation[0] = 1.0;
  s.base_pose_world.orientation[0] = 1.0;
  return s;
}

TEST(RobotView, AMalformedTargetWrenchOrStatusIsNotShownAndSaidOnce) {
  test::LogCapture log;
  Participant participant(kDomain);
  bridge::HubOptions options;
  options.ws.port = 0;
  bridge::ChannelHub hub(options);
  bridge::RobotView view(participant, hub, quadruped(), bridge::RobotViewOptions{});
  Topic<tether_TeleopTarget> target_topic(participant, "sim");
  Topic<tether_WrenchFeedback> wrench_topic(participant, "sim");
  Topic<tether_RobotStatus> status_topic(participant, "sim");
  Writer<tether_TeleopTarget> targets(participant, target_topic);
  Writer<tether_WrenchFeedback> wrenches(participant, wrench_topic);
  Writer<tether_RobotStatus> statuses(participant, status_topic);

  std::uint64_t wall_ns = 1'000'000'000;
  // Each sample is taken before the next is written (the readers keep the newest only).
  const auto taken = [&](std::uint64_t bridge::RobotViewCounts::*count, std::uint64_t n) {
    return test::waitFor(
        [&] {
          wall_ns += 1'000'000'000;  // past every rate limit
          view.poll(wall_ns);
          return view.counts().*count >= n;
        },
        10.0);
  };
  ASSERT_TRUE(test::waitFor(
      [&] {
        return targets.matchedReaders() > 0 && wrenches.matchedReaders() > 0 &&
               statuses.matchedReaders() > 0;
      },
      10.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();

  tether_TeleopTarget bad_target = goodTarget(1);
  bad_target.x_d[1] = nan;
  targets.write(bad_target);
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::targets, 1));
  targets.write(goodTarget(2));
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::targets, 2));
  tether_TeleopTarget bad_again = goodTarget(3);
  bad_again.v_d[0] = nan;
  targets.write(bad_again);
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::targets, 3));

  tether_WrenchFeedback bad_wrench{};
  bad_wrench.seq = 1;
  bad_wrench.force_world[2] = std::numeric_limits<double>::infinity();
  wrenches.write(bad_wrench);
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::wrenches, 1));
  tether_WrenchFeedback good_wrench{};
  good_wrench.seq = 2;
  good_wrench.force_world[2] = -3.0;
  wrenches.write(good_wrench);
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::wrenches, 2));

  // (A mode outside RobotMode never arrives: Cyclone refuses to write it, and its reader's checks
  // refuse it on arrival; the view reads enum fields as integers all the same.)
  tether_RobotStatus bad_status = goodStatus(1);
  bad_status.mpc_rate_hz = nan;
  statuses.write(bad_status);
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::statuses, 1));
  statuses.write(goodStatus(2));
  ASSERT_TRUE(taken(&bridge::RobotViewCounts::statuses, 2));

  EXPECT_EQ(view.counts().malformed, 4u);
  const auto published = hub.publishedPerTopic();
  EXPECT_EQ(published.at("/target"), 1u);
  EXPECT_EQ(published.at("/wrench"), 1u);
  EXPECT_EQ(published.at("/status"), 1u);
  const auto said = [&](const std::string& text) {
    return log.linesWith(text, spdlog::level::err);
  };
  ASSERT_EQ(said("a target from the operator is malformed").size(), 1u);  // once for two
  EXPECT_EQ(said("a target from the operator is malformed")[0],
            "tether_bridge: a target from the operator is malformed (not_a_number in x_d): not "
            "shown");
  EXPECT_EQ(
      said("tether_bridge: a wrench from the robot is malformed (infinite): not shown").size(), 1u);
  EXPECT_EQ(
      said("tether_bridge: a status from the robot is malformed (not_a_number): not shown").size(),
      1u);
}

}  // namespace
}  // namespace tether
