// The robot server's DDS robot client against sim_robot's DdsRobotInterface in the same process on
// loopback (domains 185 and 186, which no other Tether test uses): commands drive the simulator,
// states come back, and states with a wrong joint count or bad numbers are rejected and counted.

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "robot_server/server/dds_robot_client.hpp"
#include "sim_robot/dds_robot_interface.hpp"
#include "test/sim_robot/robot_interface_test_util.hpp"
#include "test/sim_robot/sim_test_util.hpp"

namespace tether {
namespace {

using robot_interface_test::driveTorque;
using robot_interface_test::pdCommand;
using robot_interface_test::sameState;

/// Spins (yielding) until done() or the timeout; true when done.
template <typename Predicate>
bool waitFor(Predicate done, double seconds = 5.0) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  return false;
}

// Lockstep over DDS: each physics step publishes the state, the client takes it and answers with
// a command, the simulator applies that command's drive law. The trajectory must be that of a twin
// world stepped directly with the same commands, bit for bit, and the arm must reach the target.
TEST(DdsRobotClient, DrivesTheSimulatorOverDdsAndReadsItsState) {
  constexpr int kDomain = 185;
  SteadyClock clock;
  const SimSettings settings = sim_test::armSettings();
  sim_test::Rig sim_rig(settings);
  sim_test::Rig twin(settings);
  const int n = sim_rig.world.numJoints();
  DdsRobotInterface sim(kDomain, "ri_dds_drive", n, clock);
  Participant server_participant(kDomain);
  DdsRobotClient client(server_participant, "ri_dds_drive", n, clock);
  EXPECT_EQ(client.describe(), "DDS tether/ri_dds_drive/{state,command} on domain 185");
  EXPECT_EQ(client.newestStateAge(), DdsRobotClient::kNoState);
  RobotStateSample s;
  EXPECT_FALSE(client.latestState(s));
  ASSERT_TRUE(waitFor(
      [&] { return client.stateWritersMatched() > 0 && client.commandReadersMatched() > 0; }));

  // Target: joint 1 (the base yaw, no gravity load) 0.3 rad from the nominal pose.
  const Eigen::VectorXd gravity = twin.hold.gravityCompensation(twin.world.state());
  Eigen::VectorXd q_ref = twin.hold.nominalJointPosition();
  q_ref(0) += 0.3;
  const JointCommandSample command =
      pdCommand(gravity, q_ref, Eigen::VectorXd::Zero(n), twin.hold.kp(), twin.hold.kd());
  Eigen::VectorXd tau(n);
  constexpr int kSteps = 1000;
  for (int k = 0; k < kSteps; ++k) {
    sim.publish(sim_rig.world.measurement());
    ASSERT_TRUE(waitFor([&] { return client.latestState(s) && s.seq == sim.published(); }))
        << "state " << sim.published() << " did not arrive";
    for (int j = 0; j < n; ++j) ASSERT_EQ(s.q(j), sim_rig.world.measurement().joint_position(j));
    client.sendCommand(command);  // its seq and stamp are the client's
    ASSERT_TRUE(waitFor([&] {
      sim.poll(kNsPerSecond);
      return sim.commandsAccepted() == static_cast<std::uint64_t>(k + 1);
    })) << "command "
        << k + 1 << " did not arrive";
    sim.commandTorque(sim_rig.world.measurement(), tau);
    sim_rig.world.step(tau);
    twin.world.step(driveTorque(command, twin.world.measurement()));
  }
  EXPECT_TRUE(sameState(sim_rig.world.state(), twin.world.state()));
  EXPECT_NEAR(sim_rig.world.state().joint_position(0), q_ref(0), 0.02);
  EXPECT_EQ(client.statesAccepted(), static_cast<std::uint64_t>(kSteps));
  EXPECT_EQ(client.statesRejected(), 0u);
  EXPECT_EQ(client.commandsSent(), static_cast<std::uint64_t>(kSteps));
  EXPECT_EQ(sim.commandsRejected(), 0u);
  EXPECT_LT(client.newestStateAge(), kNsPerSecond);

  // A silent robot ages.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_TRUE(client.latestState(s));  // the newest stays available
  EXPECT_GE(client.newestStateAge(), 30'000'000);

  // A command for another joint count is not sent.
  JointCommandSample wrong = command;
  wrong.setJoints(3);
  client.sendCommand(wrong);
  EXPECT_EQ(client.commandsSent(), static_cast<std::uint64_t>(kSteps));
  EXPECT_EQ(client.commandsDropped(), 1u);
}

// States from a raw writer: a wrong joint count, a NaN and a stale stamp are rejected and counted,
// and latestState() keeps returning the newest accepted state.
TEST(DdsRobotClient, RejectsAndCountsBadStates) {
  constexpr int kDomain = 186;
  SteadyClock clock;
  constexpr int kJoints = 6;
  Participant robot_participant(kDomain);
  Topic<tether_RobotState> state_topic(robot_participant, "ri_dds_bad");
  Writer<tether_RobotState> writer(robot_participant, state_topic);
  Participant server_participant(kDomain);
  DdsRobotClient client(server_participant, "ri_dds_bad", kJoints, clock);
  ASSERT_TRUE(waitFor([&] { return writer.matchedReaders() > 0; }));

  tether_RobotState good{};
  good.num_joints = kJoints;
  for (int j = 0; j < kJoints; ++j) good.q[j] = 0.5 + j;
  good.base_pose_world.orientation[0] = 1.0;
  std::uint64_t seq = 0;
  RobotStateSample s;
  const auto send = [&](tether_RobotState m, std::uint64_t expected_handled) {
    m.seq = ++seq;
    if (m.stamp_ns == 0) m.stamp_ns = clock.now();
    writer.write(m);
    return waitFor([&] {
      client.latestState(s);
      return client.statesAccepted() + client.statesRejected() == expected_handled;
    });
  };

  ASSERT_TRUE(send(good, 1));
  ASSERT_TRUE(client.latestState(s));
  EXPECT_EQ(s.q(5), 5.5);

  tether_RobotState wrong_count = good;
  wrong_count.num_joints = 18;
  wrong_count.q[5] = 9.0;
  ASSERT_TRUE(send(wrong_count, 2));
  tether_RobotState not_a_number = good;
  not_a_number.q[5] = 9.0;
  not_a_number.dq[2] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(send(not_a_number, 3));
  tether_RobotState stale = good;
  stale.q[5] = 9.0;
  stale.stamp_ns = clock.now() - kNsPerSecond;
  ASSERT_TRUE(send(stale, 4));
  tether_RobotState too_fast = good;
  too_fast.q[5] = 9.0;
  too_fast.dq[0] = 1e3;  // beyond RobotStateLimits::max_abs_velocity
  ASSERT_TRUE(send(too_fast, 5));

  EXPECT_EQ(client.statesAccepted(), 1u);
  EXPECT_EQ(client.statesRejected(), 4u);
  EXPECT_EQ(client.wrongJointCount(), 1u);
  EXPECT_EQ(client.rejects()[RejectReason::kNotANumber], 1u);
  EXPECT_EQ(client.rejects()[RejectReason::kStale], 1u);
  EXPECT_EQ(client.rejects()[RejectReason::kOutOfBounds], 1u);
  ASSERT_TRUE(client.latestState(s));
  EXPECT_EQ(s.seq, 1u);  // none of the rejected ones
  EXPECT_EQ(s.q(5), 5.5);

  tether_RobotState newer = good;
  newer.q[5] = 5.25;
  ASSERT_TRUE(send(newer, 6));
  ASSERT_TRUE(client.latestState(s));
  EXPECT_EQ(s.seq, seq);
  EXPECT_EQ(s.q(5), 5.25);
  EXPECT_EQ(client.statesAccepted(), 2u);
}

TEST(DdsRobotClient, RefusesAJointCountTheWireCannotCarry) {
  SteadyClock clock;
  Participant participant(187);
  EXPECT_THROW(DdsRobotClient(participant, "ri_dds_size", 0, clock), std::invalid_argument);
  EXPECT_THROW(DdsRobotClient(participant, "ri_dds_size", 25, clock), std::invalid_argument);
}

}  // namespace
}  // namespace tether
