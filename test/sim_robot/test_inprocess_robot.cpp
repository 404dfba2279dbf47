// The in-process simulator behind the RobotInterface: in lockstep it is exactly SimWorld stepped
// with the command's drive law at every physics step, falls back after the command timeout, and
// repeats itself; in real time its physics thread paces, exchanges and stops cleanly.

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "sim_robot/inprocess_robot.hpp"
#include "test/sim_robot/robot_interface_test_util.hpp"
#include "test/sim_robot/sim_test_util.hpp"

namespace tether {
namespace {

using robot_interface_test::driveTorque;
using robot_interface_test::pdCommand;
using robot_interface_test::sameState;

/// The command a controller would send at time t from a received state: the hold gains around a
/// reference oscillating about the nominal pose, feed-forward 0.8 of the nominal gravity
/// compensation plus 0.2 of the state's measured torques.
JointCommandSample oscillatingCommand(const sim_test::Rig& rig, const Eigen::VectorXd& gravity,
                                      double t,
                                      const Eigen::Ref<const Eigen::VectorXd>& measured_tau) {
  const int n = rig.world.numJoints();
  const double w = 2.0 * M_PI * 2.0;
  Eigen::VectorXd q_ref = rig.hold.nominalJointPosition();
  Eigen::VectorXd dq_ref(n), tau_ff(n);
  for (int j = 0; j < n; ++j) {
    q_ref(j) += 0.05 * std::sin(w * t + 0.3 * j);
    dq_ref(j) = 0.05 * w * std::cos(w * t + 0.3 * j);
    tau_ff(j) = 0.8 * gravity(j) + 0.2 * measured_tau(j);
  }
  return pdCommand(tau_ff, q_ref, dq_ref, rig.hold.kp(), rig.hold.kd());
}

TEST(InProcessRobotLockstep, IsSimWorldSteppedWithTheDriveLawAtEveryPhysicsStep) {
  const SimSettings settings = sim_test::quadrupedSettings();
  SimClock clock;
  InProcessRobot robot(settings, clock);
  sim_test::Rig twin(settings);  // stepped directly, torques from driveTorque at every step
  sim_test::Rig held(settings);  // the same commands with the torque held between commands
  const Eigen::VectorXd gravity = twin.hold.gravityCompensation(twin.world.state());
  const TimeNs dt = secondsToNs(settings.timeStep());
  const int n = robot.numJoints();
  const double z0 = twin.world.state().base_pose_world.translation.z();

  RobotStateSample s;
  JointCommandSample command{}, held_command{};
  Eigen::VectorXd held_tau(n);
  double max_excursion = 0.0;
  constexpr int kSteps = 600;
  for (int k = 0; k < kSteps; ++k) {
    if (k % 2 == 0) {  // the controller at half the physics rate
      ASSERT_TRUE(robot.latestState(s));
      const SimState& m = twin.world.measurement();
      ASSERT_EQ(s.numJoints(), n);
      ASSERT_EQ(s.seq, static_cast<std::uint64_t>(k + 1));
      ASSERT_EQ(s.stamp_ns, clock.now());
      for (int j = 0; j < n; ++j) {
        ASSERT_EQ(s.q(j), m.joint_position(j)) << "step " << k << " joint " << j;
        ASSERT_EQ(s.dq(j), m.joint_velocity(j)) << "step " << k << " joint " << j;
        ASSERT_EQ(s.tau(j), m.joint_torque(j)) << "step " << k << " joint " << j;
      }
      const double t = nsToSeconds(clock.now());
      robot.sendCommand(oscillatingCommand(twin, gravity, t, s.tau));
      command = oscillatingCommand(twin, gravity, t, m.joint_torque);
      held_command = oscillatingCommand(held, gravity, t, held.world.measurement().joint_torque);
      held_tau = driveTorque(held_command, held.world.measurement());
    }
    clock.advance(dt);
    robot.step();
    twin.world.step(driveTorque(command, twin.world.measurement()));
    held.world.step(held_tau);
    max_excursion = std::max(max_excursion,
                             (twin.world.state().joint_position - twin.hold.nominalJointPosition())
                                 .cwiseAbs()
                                 .maxCoeff());
  }
  EXPECT_TRUE(sameState(robot.world().state(), twin.world.state()));
  EXPECT_EQ(robot.steps(), static_cast<std::uint64_t>(kSteps));
  EXPECT_EQ(robot.commandsTaken(), static_cast<std::uint64_t>(kSteps / 2));
  EXPECT_EQ(robot.fallbackSteps(), 0u);
  EXPECT_EQ(robot.commandsRejected(), 0u);
  // The run is not trivial: the joints followed the reference and the robot kept standing.
  EXPECT_GT(max_excursion, 0.02);
  EXPECT_NEAR(robot.world().state().base_pose_world.translation.z(), z0, 0.03);
  // A drive that held its torque between commands would have gone elsewhere.
  EXPECT_GT((held.world.state().joint_position - twin.world.state().joint_position).norm(), 1e-9);
}

TEST(InProcessRobotLockstep, FallsBackToTheHoldControllerAfterTheCommandTimeout) {
  const SimSettings settings = sim_test::armSettings();
  SimClock clock;
  InProcessRobot robot(settings, clock);  // default: 0.1 s timeout, hold controller
  ASSERT_EQ(robot.options().command_timeout, 100'000'000);
  sim_test::Rig twin(settings);
  const int n = robot.numJoints();
  const Eigen::VectorXd gravity = twin.hold.gravityCompensation(twin.world.state());
  const Eigen::VectorXd q_ref =
      twin.hold.nominalJointPosition() + Eigen::VectorXd::Constant(n, 0.05);
  const JointCommandSample command =
      pdCommand(gravity, q_ref, Eigen::VectorXd::Zero(n), twin.hold.kp(), twin.hold.kd());
  const TimeNs dt = 1'000'000;
  ASSERT_EQ(secondsToNs(settings.timeStep()), dt);

  // Nothing yet: the hold controller from the first step, frozen at the posture measured then.
  twin.hold.freeze(twin.world.measurement());
  for (int k = 0; k < 5; ++k) {
    clock.advance(dt);
    robot.step();
    twin.world.step(twin.hold.torque(twin.world.measurement()));
  }
  EXPECT_EQ(robot.fallbackSteps(), 5u);

  // Sent at t = 5 ms: applied while at most 100 ms old (steps at 6 .. 105 ms), then the fallback.
  const TimeNs sent = clock.now();
  robot.sendCommand(command);
  Eigen::VectorXd frozen;
  for (int k = 0; k < 150; ++k) {
    clock.advance(dt);
    robot.step();
    const bool fresh = clock.now() - sent <= 100'000'000;
    if (!fresh && frozen.size() == 0) {
      // The fallback engages: it holds the posture the command left, not the nominal one.
      frozen = twin.world.measurement().joint_position;
      twin.hold.freeze(twin.world.measurement());
    }
    twin.world.step(fresh ? driveTorque(command, twin.world.measurement())
                          : twin.hold.torque(twin.world.measurement()));
  }
  EXPECT_TRUE(sameState(robot.world().state(), twin.world.state()));
  EXPECT_GT((frozen - twin.hold.nominalJointPosition()).cwiseAbs().maxCoeff(), 0.03);
  EXPECT_EQ(robot.holdController().reference(), frozen);
  EXPECT_EQ(robot.steps(), 155u);
  EXPECT_EQ(robot.commandsTaken(), 1u);
  EXPECT_EQ(robot.fallbackSteps(), 5u + 50u);

  // Refused commands are counted and never taken.
  JointCommandSample wrong_count = command;
  wrong_count.setJoints(3);
  JointCommandSample not_a_number = command;
  not_a_number.q_ref(2) = std::numeric_limits<double>::quiet_NaN();
  robot.sendCommand(wrong_count);
  robot.sendCommand(not_a_number);
  clock.advance(dt);
  robot.step();
  twin.world.step(twin.hold.torque(twin.world.measurement()));
  EXPECT_EQ(robot.commandsRejected(), 2u);
  EXPECT_EQ(robot.commandsTaken(), 1u);
  EXPECT_EQ(robot.fallbackSteps(), 56u);

  // A fresh command ends the fallback.
  robot.sendCommand(command);
  for (int k = 0; k < 10; ++k) {
    clock.advance(dt);
    robot.step();
    twin.world.step(driveTorque(command, twin.world.measurement()));
  }
  EXPECT_TRUE(sameState(robot.world().state(), twin.world.state()));
  EXPECT_EQ(robot.commandsTaken(), 2u);
  EXPECT_EQ(robot.fallbackSteps(), 56u);

  RobotStateSample s;
  ASSERT_TRUE(robot.latestState(s));
  EXPECT_EQ(s.seq, 1u + robot.steps());
  EXPECT_EQ(s.stamp_ns, clock.now());
  for (int j = 0; j < n; ++j) EXPECT_EQ(s.q(j), twin.world.state().joint_position(j));
}

TEST(InProcessRobotLockstep, FallsBackToZeroTorqueAfterASettableTimeout) {
  const SimSettings settings = sim_test::armSettings();
  SimClock clock;
  InProcessRobotOptions options;
  options.command_timeout = 20'000'000;
  options.fallback = CommandFallback::kZeroTorque;
  InProcessRobot robot(settings, clock, options);
  const int n = robot.numJoints();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd q0 = robot.world().state().joint_position;
  robot.sendCommand(pdCommand(Eigen::VectorXd::Constant(n, 0.3), zero, zero, zero, zero));
  for (int k = 1; k <= 30; ++k) {
    clock.advance(1'000'000);
    robot.step();
    const double expected = k <= 20 ? 0.3 : 0.0;  // the command is k ms old at step k
    for (int j = 0; j < n; ++j) {
      ASSERT_EQ(robot.world().state().joint_torque(j), expected) << "step " << k << " joint " << j;
    }
  }
  EXPECT_EQ(robot.fallbackSteps(), 10u);
  // Unpowered, the arm sags under gravity.
  EXPECT_GT((robot.world().state().joint_position - q0).cwiseAbs().maxCoeff(), 1e-4);
}

/// Runs a robot with sensor noise under state-dependent commands and returns its final state.
SimState noisyRun(std::uint64_t seed) {
  SimSettings settings = sim_test::quadrupedSettings();
  settings.noise.seed = seed;
  settings.noise.joint_position = 1e-3;
  settings.noise.joint_velocity = 1e-2;
  settings.noise.base_position = 1e-3;
  SimClock clock;
  InProcessRobot robot(settings, clock);
  sim_test::Rig rig(settings);  // the nominal pose and gains
  const Eigen::VectorXd gravity = rig.hold.gravityCompensation(rig.world.state());
  RobotStateSample s;
  for (int k = 0; k < 300; ++k) {
    robot.latestState(s);
    robot.sendCommand(oscillatingCommand(rig, gravity, nsToSeconds(clock.now()), s.tau));
    clock.advance(secondsToNs(settings.timeStep()));
    robot.step();
  }
  return robot.world().state();
}

TEST(InProcessRobotLockstep, RepeatsItselfExactlyWithNoise) {
  const SimState a = noisyRun(7);
  const SimState b = noisyRun(7);
  const SimState c = noisyRun(8);
  EXPECT_TRUE(sameState(a, b));
  // The noise reaches the trajectory through the measured state: another seed, another run.
  EXPECT_GT((a.joint_position - c.joint_position).norm(), 1e-9);
}

TEST(InProcessRobotRealtime, StepsOnItsOwnThreadAndStopsCleanly) {
  const SimSettings settings = sim_test::armSettings();
  SteadyClock clock;
  InProcessRobotOptions options;
  options.fallback = CommandFallback::kZeroTorque;  // only the commands keep the arm up
  InProcessRobot robot(settings, clock, options);
  sim_test::Rig rig(settings);
  const int n = robot.numJoints();
  const Eigen::VectorXd nominal = rig.hold.nominalJointPosition();
  const JointCommandSample command =
      pdCommand(rig.hold.gravityCompensation(rig.world.state()), nominal, Eigen::VectorXd::Zero(n),
                rig.hold.kp(), rig.hold.kd());
  EXPECT_NE(robot.describe().find("lockstep"), std::string::npos) << robot.describe();

  const TimeNs t0 = clock.now();
  robot.sendCommand(command);
  robot.start();
  EXPECT_TRUE(robot.running());
  EXPECT_NE(robot.describe().find("real-time"), std::string::npos) << robot.describe();
  EXPECT_THROW(robot.step(), std::logic_error);
  EXPECT_THROW(robot.start(), std::logic_error);
  RobotStateSample s;
  std::uint64_t last_seq = 0;
  while (clock.now() - t0 < 300'000'000) {
    ASSERT_TRUE(robot.latestState(s));
    ASSERT_GE(s.seq, last_seq);
    last_seq = s.seq;
    robot.sendCommand(command);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  robot.stop();
  const TimeNs t1 = clock.now();
  EXPECT_FALSE(robot.running());
  const std::uint64_t steps = robot.steps();
  EXPECT_GT(steps, 0u);
  // Paced, never ahead of the wall clock: step k starts at the earliest at start + k periods.
  const TimeNs period = secondsToNs(settings.timeStep());
  EXPECT_LE(steps, static_cast<std::uint64_t>((t1 - t0) / period) + 1);
  std::printf(
      "real time: %llu steps in %.3f s (%.0f Hz, physics %.0f Hz), %llu late, %llu dropped\n",
      static_cast<unsigned long long>(steps), nsToSeconds(t1 - t0),
      static_cast<double>(steps) / nsToSeconds(t1 - t0), settings.rate_hz,
      static_cast<unsigned long long>(robot.lateSteps()),
      static_cast<unsigned long long>(robot.droppedSteps()));
  EXPECT_GT(robot.commandsTaken(), 0u);
  // Held by the commands (the fallback is zero torque, under which the arm would fall).
  EXPECT_LT((robot.world().state().joint_position - nominal).cwiseAbs().maxCoeff(), 0.02);
  ASSERT_TRUE(robot.latestState(s));
  EXPECT_EQ(s.seq, 1u + steps);  // every step published its state

  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(robot.steps(), steps);  // the thread is gone
  robot.step();                     // and lockstep works again
  EXPECT_EQ(robot.steps(), steps + 1);
}

TEST(InProcessRobotRealtime, TheDestructorStopsARunningRobot) {
  SteadyClock clock;
  std::uint64_t steps = 0;
  {
    InProcessRobot robot(sim_test::armSettings(), clock);
    robot.start();
    const TimeNs t0 = clock.now();
    while (robot.steps() == 0 && clock.now() - t0 < 5 * kNsPerSecond) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    steps = robot.steps();
  }
  EXPECT_GT(steps, 0u);
}

TEST(InProcessRobotRealtime, RefusesASimulatedClock) {
  SimClock clock;
  InProcessRobot robot(sim_test::armSettings(), clock);
  EXPECT_THROW(robot.start(), std::logic_error);
  EXPECT_FALSE(robot.running());
}

}  // namespace
}  // namespace tether
