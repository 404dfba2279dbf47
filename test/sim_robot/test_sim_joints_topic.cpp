// The joint names on tether/<robot>/joints (DDS domain 228, which no other Tether test uses):
// sim_robot's DdsRobotInterface publishes them, the robot server's DdsRobotClient takes a state
// only once they are its model's; other names are an error naming both lists and no state is
// taken; a driver that publishes none is named once, after 2 s, and then only the count is
// checked.

#include <chrono>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "protocol/streams.hpp"
#include "robot_server/server/dds_robot_client.hpp"
#include "sim_robot/dds_robot_interface.hpp"
#include "test/sim_robot/sim_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

using ::testing::HasSubstr;
using Check = DdsRobotClient::JointNamesCheck;

constexpr int kDomain = 228;

template <typename Predicate>
bool waitFor(Predicate done, double seconds = 5.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
}

/// Publishes states until the client has taken one or the time is up; true when it took one.
bool stateArrives(DdsRobotInterface& sim, const SimState& state, DdsRobotClient& client,
                  double seconds) {
  RobotStateSample out;
  return waitFor(
      [&] {
        sim.publish(state);
        return client.latestState(out);
      },
      seconds);
}

const std::vector<std::string> kModelJoints = {"FR_hip", "FR_thigh", "FR_calf"};

SimState threeJointState() {
  SimState s;
  s.joint_position = Eigen::Vector3d(0.1, 0.2, 0.3);
  s.joint_velocity = Eigen::Vector3d::Zero();
  s.joint_torque = Eigen::Vector3d::Zero();
  s.feet.resize(4);
  return s;
}

TEST(JointsTopic, IsNamedAfterTheRobot) {
  EXPECT_EQ(topicName("go1", Stream::kJoints), "tether/go1/joints");
  EXPECT_TRUE(defaultQos(Stream::kJoints).reliable);
  EXPECT_TRUE(defaultQos(Stream::kJoints).transient_local);
}

TEST(JointsTopic, TheModelsNamesLetStatesThrough) {
  SteadyClock clock;
  DdsRobotInterface sim(kDomain, "jt_match", kModelJoints, "go1", clock);
  EXPECT_EQ(sim.jointsTopic(), "tether/jt_match/joints");
  Participant server(kDomain);
  test::LogCapture log;
  DdsRobotClient client(server, "jt_match", 3, clock, {}, {}, nullptr, kModelJoints);
  EXPECT_EQ(client.jointNamesCheck(), Check::kAwaiting);
  ASSERT_TRUE(stateArrives(sim, threeJointState(), client, 5.0));
  EXPECT_EQ(client.jointNamesCheck(), Check::kMatch);
  EXPECT_EQ(log.linesWith("are the model's", spdlog::level::info).size(), 1u);
  EXPECT_TRUE(log.linesWith("joints", spdlog::level::err).empty());
}

// Unitree's FL leg where the model has FR: an error line naming both lists and the first
// difference; no state is taken and no command goes out, however long the robot publishes.
TEST(JointsTopic, OtherNamesAreRefusedNamingBoth) {
  SteadyClock clock;
  DdsRobotInterface sim(kDomain, "jt_other", {"FL_hip", "FL_thigh", "FL_calf"}, "go1", clock);
  Participant server(kDomain);
  test::LogCapture log;
  DdsRobotClient client(server, "jt_other", 3, clock, {}, {}, nullptr, kModelJoints);
  ASSERT_TRUE(waitFor([&] {
    sim.publish(threeJointState());
    RobotStateSample out;
    EXPECT_FALSE(client.latestState(out));
    return client.jointNamesCheck() == Check::kMismatch;
  }));
  EXPECT_FALSE(stateArrives(sim, threeJointState(), client, 0.3));
  EXPECT_GT(client.statesRefusedForNames(), 0u);
  EXPECT_EQ(client.statesAccepted(), 0u);
  JointCommandSample command;
  command.setJoints(3);
  client.sendCommand(command);
  EXPECT_EQ(client.commandsSent(), 0u);
  EXPECT_EQ(client.commandsDropped(), 1u);
  const auto lines = log.linesWith("tether/jt_other/joints", spdlog::level::err);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_THAT(lines[0], HasSubstr("[FL_hip, FL_thigh, FL_calf]"));
  EXPECT_THAT(lines[0], HasSubstr("[FR_hip, FR_thigh, FR_calf]"));
  EXPECT_THAT(lines[0],
              HasSubstr("first difference at index 0: robot interface 'FL_hip', model 'FR_hip'"));
  EXPECT_THAT(lines[0], HasSubstr("(go1)"));
}

// A count mismatch on the joints topic is an error too (the states' count is refused anyway).
TEST(JointsTopic, AnotherCountIsAnError) {
  SteadyClock clock;
  DdsRobotInterface sim(kDomain, "jt_count", {"FR_hip", "FR_thigh"}, "go1", clock);
  Participant server(kDomain);
  test::LogCapture log;
  DdsRobotClient client(server, "jt_count", 3, clock, {}, {}, nullptr, kModelJoints);
  ASSERT_TRUE(waitFor([&] {
    RobotStateSample out;
    client.latestState(out);
    return client.jointNamesCheck() == Check::kMismatch;
  }));
  const auto lines = log.linesWith("tether/jt_count/joints", spdlog::level::err);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_THAT(lines[0], HasSubstr("has 2 joints"));
  EXPECT_THAT(lines[0], HasSubstr("the model 3 joints"));
  EXPECT_THAT(lines[0], HasSubstr("index 2: robot interface '(none)', model 'FR_calf'"));
}

// A driver without the joints topic: nothing is taken for 2 s after its first state, then one
// warning line and states flow (their count still checked).
TEST(JointsTopic, ADriverWithoutNamesIsWarnedAboutOnceAfterTwoSeconds) {
  SteadyClock clock;
  DdsRobotInterface sim(kDomain, "jt_none", 3, clock);
  Participant server(kDomain);
  test::LogCapture log;
  DdsRobotClient client(server, "jt_none", 3, clock, {}, {}, nullptr, kModelJoints);
  EXPECT_FALSE(stateArrives(sim, threeJointState(), client, 1.5));
  ASSERT_TRUE(stateArrives(sim, threeJointState(), client, 5.0));
  EXPECT_EQ(client.jointNamesCheck(), Check::kNeverPublished);
  const std::string warning = "driver publishes no joint names: only the count is checked";
  EXPECT_EQ(log.linesWith(warning, spdlog::level::warn).size(), 1u);
  EXPECT_TRUE(stateArrives(sim, threeJointState(), client, 1.0));
  EXPECT_EQ(log.linesWith(warning, spdlog::level::warn).size(), 1u);
}

// No names given to the client (the server's old path): no check, no wait.
TEST(JointsTopic, AClientWithoutNamesChecksNothing) {
  SteadyClock clock;
  DdsRobotInterface sim(kDomain, "jt_unchecked", {"a", "b", "c"}, "x", clock);
  Participant server(kDomain);
  DdsRobotClient client(server, "jt_unchecked", 3, clock);
  EXPECT_EQ(client.jointNamesCheck(), Check::kNotChecked);
  EXPECT_TRUE(stateArrives(sim, threeJointState(), client, 5.0));
}

}  // namespace
}  // namespace tether
