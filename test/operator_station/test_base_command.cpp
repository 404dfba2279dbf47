// The operator's base command: the rate band at the device's workspace edge (against its closed
// form: speed, spring force, the hand the coupling sees, hysteresis, the rate limit, frames), and
// the second inputs (gamepad events, keys through a pipe).

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/rotations.hpp"
#include "operator_station/device/base_input.hpp"
#include "operator_station/device/replay_device.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "operator_station/teleop/rate_band.hpp"

namespace tether {
namespace {

constexpr double kDt = 0.001;

RateBandParameters band() {
  RateBandParameters p;
  p.enabled = true;
  p.workspace_radius_m = 0.08;  // r_in = 0.06, band 2 cm
  p.band_fraction = 0.25;
  p.max_speed_m_s = 0.4;
  p.max_accel_m_s2 = 0.8;
  p.band_stiffness_n_per_m = 200.0;
  p.hysteresis_m = 0.002;
  return p;
}

Eigen::Matrix3d yaw(double angle) {
  return eulerZyxToRotation<double>(Eigen::Vector3d(angle, 0.0, 0.0));
}

/// Holds the hand at x_h for `seconds` of ticks.
const RateBandOutput& hold(RateBand& b, const Eigen::Vector3d& x_h, const Eigen::Matrix3d& R,
                           double seconds, const Eigen::Vector3d& v_h = Eigen::Vector3d::Zero(),
                           bool engaged = true) {
  const int ticks = static_cast<int>(std::lround(seconds / kDt));
  for (int i = 0; i < ticks - 1; ++i) b.update(x_h, v_h, R, engaged, kDt);
  return b.update(x_h, v_h, R, engaged, kDt);
}

TEST(RateBand, InsideTheInnerRadiusTheHandIsPositionControlOnly) {
  RateBand b(band());
  const Eigen::Vector3d x_h(0.04, -0.03, 0.07);  // horizontal 5 cm < 6 cm, however high
  const Eigen::Vector3d v_h(0.1, 0.2, -0.1);
  const RateBandOutput& out = hold(b, x_h, yaw(0.3), 0.5, v_h);
  EXPECT_FALSE(out.in_band);
  EXPECT_TRUE(out.command.isZero());
  EXPECT_TRUE(out.force_h.isZero());
  EXPECT_TRUE(out.hand_h.isApprox(x_h, 1e-15));
  EXPECT_TRUE(out.hand_velocity_h.isApprox(v_h, 1e-15));
  EXPECT_NEAR(out.depth_m, 0.05 - 0.06, 1e-15);
}

TEST(RateBand, InTheBandTheBaseMovesAlongTheExcursionInTheRobotsYawFrame) {
  RateBand b(band());
  const double device_yaw = M_PI / 2;  // device x is the robot's y
  const Eigen::Matrix3d R = yaw(device_yaw);
  // 7 cm along device (cos 30, sin 30), 2 cm up: 1 cm into the 2 cm band.
  const Eigen::Vector3d x_h(0.07 * std::cos(M_PI / 6), 0.07 * std::sin(M_PI / 6), 0.02);
  const Eigen::Vector3d v_h(0.05 * std::cos(M_PI / 6), 0.05 * std::sin(M_PI / 6), 0.01);
  const RateBandOutput& out = hold(b, x_h, R, 1.0, v_h);
  ASSERT_TRUE(out.in_band);
  const Eigen::Vector2d n = (R * x_h).head<2>().normalized();  // the excursion's direction in F_r
  EXPECT_NEAR(n.x(), std::cos(M_PI / 6 + device_yaw), 1e-12);
  // Half the band: half the speed, along n in F_r (rate limit long settled: 0.2 m/s at 0.8 m/s^2).
  EXPECT_NEAR(out.command.velocity_robot.x(), 0.2 * n.x(), 1e-12);
  EXPECT_NEAR(out.command.velocity_robot.y(), 0.2 * n.y(), 1e-12);
  EXPECT_EQ(out.command.yaw_rate, 0.0);
  // The spring pushes back 200 N/m * 1 cm = 2 N towards r_in, horizontal, in device axes.
  const Eigen::Vector3d force_expected = -2.0 * R.transpose() * Eigen::Vector3d(n.x(), n.y(), 0);
  EXPECT_TRUE(out.force_h.isApprox(force_expected, 1e-12)) << out.force_h.transpose();
  EXPECT_NEAR(out.force_h.norm(), 2.0, 1e-12);
  EXPECT_NEAR(out.force_h.z(), 0.0, 1e-15);
  // The coupling sees the hand at r_in along its direction, at its own height, and without the
  // outward part of its velocity (here all of its horizontal velocity is outward).
  EXPECT_NEAR(out.hand_h.head<2>().norm(), 0.06, 1e-12);
  EXPECT_NEAR(out.hand_h.z(), 0.02, 1e-15);
  EXPECT_TRUE(out.hand_h.head<2>().normalized().isApprox(x_h.head<2>().normalized(), 1e-12));
  EXPECT_NEAR(out.hand_velocity_h.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(out.hand_velocity_h.z(), 0.01, 1e-15);
  // Beyond R the speed stays at its maximum; the spring keeps growing.
  const RateBandOutput& edge = hold(b, x_h * (0.09 / 0.07), R, 1.0);
  EXPECT_NEAR(edge.command.velocity_robot.norm(), 0.4, 1e-12);
  EXPECT_NEAR(edge.force_h.norm(), 200.0 * (0.09 * std::hypot(x_h.x(), x_h.y()) / 0.07 - 0.06),
              1e-9);
}

TEST(RateBand, TheCommandIsRateLimitedAndTheClutchStopsIt) {
  RateBand b(band());
  const Eigen::Vector3d x_h(0.08, 0.0, 0.0);  // at R: full speed, 0.4 m/s, +x
  // 0.8 m/s^2: 0.1 s gives 0.08 m/s, the goal is reached after 0.5 s.
  EXPECT_NEAR(hold(b, x_h, yaw(0), 0.1).command.velocity_robot.x(), 0.08, 1e-9);
  EXPECT_NEAR(hold(b, x_h, yaw(0), 0.5).command.velocity_robot.x(), 0.4, 1e-12);
  // Clutch released: no spring, the hand is the coupling's as it is, the command ramps down.
  const RateBandOutput& out = hold(b, x_h, yaw(0), 0.25, Eigen::Vector3d::Zero(), false);
  EXPECT_FALSE(out.in_band);
  EXPECT_TRUE(out.force_h.isZero());
  EXPECT_TRUE(out.hand_h.isApprox(x_h));
  EXPECT_NEAR(out.command.velocity_robot.x(), 0.4 - 0.2, 1e-9);
  EXPECT_TRUE(hold(b, x_h, yaw(0), 0.3, Eigen::Vector3d::Zero(), false).command.isZero());
}

TEST(RateBand, HysteresisAtTheInnerRadiusAndAContinuousHand) {
  RateBand b(band());
  // 1 mm past r_in: the spring and the clamp act, but the band is not entered (2 mm).
  const RateBandOutput& near = hold(b, Eigen::Vector3d(0.061, 0, 0), yaw(0), 0.2);
  EXPECT_FALSE(near.in_band);
  EXPECT_TRUE(near.command.isZero());
  EXPECT_NEAR(near.force_h.x(), -0.2, 1e-12);
  EXPECT_NEAR(near.hand_h.x(), 0.06, 1e-15);
  // Entered at 3 mm; then at 1 mm inside r_in it is still in the band (left at 2 mm inside).
  EXPECT_TRUE(hold(b, Eigen::Vector3d(0.063, 0, 0), yaw(0), 0.2).in_band);
  const RateBandOutput& inside = hold(b, Eigen::Vector3d(0.059, 0, 0), yaw(0), 0.001);
  EXPECT_TRUE(inside.in_band);
  EXPECT_TRUE(inside.force_h.isZero());  // no spring inside r_in
  EXPECT_NEAR(inside.hand_h.x(), 0.059, 1e-15);
  EXPECT_FALSE(hold(b, Eigen::Vector3d(0.0575, 0, 0), yaw(0), 0.001).in_band);
  // The hand the coupling sees is continuous across r_in.
  RateBand c(band());
  const double a = c.update({0.06 - 1e-7, 0, 0}, {}, yaw(0), true, kDt).hand_h.x();
  const double z = c.update({0.06 + 1e-7, 0, 0}, {}, yaw(0), true, kDt).hand_h.x();
  EXPECT_NEAR(a, z, 2e-7);
}

TEST(RateBand, VerticalExcursionNeverDrivesTheBaseAndADisabledBandDoesNothing) {
  RateBand b(band());
  EXPECT_TRUE(hold(b, Eigen::Vector3d(0.0, 0.01, 0.2), yaw(0), 0.5).command.isZero());
  RateBandParameters off = band();
  off.enabled = false;
  RateBand d(off);
  const RateBandOutput& out = hold(d, Eigen::Vector3d(0.08, 0, 0), yaw(0), 0.5);
  EXPECT_TRUE(out.command.isZero());
  EXPECT_TRUE(out.force_h.isZero());
  EXPECT_TRUE(out.hand_h.isApprox(Eigen::Vector3d(0.08, 0, 0)));
}

TEST(RateBand, BadParametersAreNamed) {
  RateBandParameters p = band();
  p.band_fraction = 1.0;
  try {
    RateBand b(p);
    FAIL() << "accepted band_fraction 1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("band_fraction"), std::string::npos) << e.what();
  }
  p = band();
  p.hysteresis_m = 0.02;
  EXPECT_THROW(RateBand{p}, std::invalid_argument);
}

TEST(BaseInput, GamepadSticksGiveVelocityAndYawRateInTheRobotFrame) {
  BaseInputParameters p;
  p.max_speed_m_s = 0.5;
  p.max_yaw_rate_rad_s = 1.0;
  p.deadzone = 0.1;
  GamepadBaseInput pad("/dev/null", p);
  for (int code : {ABS_X, ABS_Y, ABS_RX}) pad.setAxisRange(code, 0, 200);  // centre 100
  auto event = [&](int code, int value) {
    input_event e{};
    e.type = EV_ABS;
    e.code = static_cast<std::uint16_t>(code);
    e.value = value;
    pad.applyEvent(e);
  };
  EXPECT_TRUE(pad.command().isZero());
  event(ABS_Y, 0);  // stick fully up: forward at full speed
  EXPECT_NEAR(pad.command().velocity_robot.x(), 0.5, 1e-12);
  EXPECT_NEAR(pad.command().velocity_robot.y(), 0.0, 1e-12);
  event(ABS_Y, 105);  // within the deadzone: nothing
  EXPECT_TRUE(pad.command().isZero());
  event(ABS_Y, 55);  // 45 % up: (0.45 - 0.1) / 0.9 of full speed
  EXPECT_NEAR(pad.command().velocity_robot.x(), 0.5 * 0.35 / 0.9, 1e-12);
  event(ABS_Y, 0);
  event(ABS_X, 0);  // up and left: no faster than straight ahead
  EXPECT_NEAR(pad.command().velocity_robot.norm(), 0.5, 1e-12);
  EXPECT_NEAR(pad.command().velocity_robot.y(), 0.5 / std::sqrt(2.0), 1e-12);
  event(ABS_RX, 200);  // right stick right: turn right
  EXPECT_NEAR(pad.command().yaw_rate, -1.0, 1e-12);
}

TEST(BaseInput, KeysHoldTheirAxisForHoldSecondsAndSpaceStops) {
  BaseInputParameters p;
  p.max_speed_m_s = 0.3;
  p.max_yaw_rate_rad_s = 0.6;
  p.hold_s = 0.5;
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  KeyboardBaseInput keys(p, pipe_fds[0]);
  keys.open();
  const TimeNs t0 = secondsToNs(100.0);
  EXPECT_TRUE(keys.read(t0).isZero());
  ASSERT_EQ(write(pipe_fds[1], "wa", 2), 2);
  const BaseCommand c = keys.read(t0);
  EXPECT_NEAR(c.velocity_robot.x(), 0.3 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.velocity_robot.y(), 0.3 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(keys.read(t0 + secondsToNs(0.49)).velocity_robot.norm(), 0.3, 1e-12);
  EXPECT_TRUE(keys.read(t0 + secondsToNs(0.51)).isZero());  // no repeat: released
  ASSERT_EQ(write(pipe_fds[1], "e", 1), 1);
  EXPECT_NEAR(keys.read(t0 + secondsToNs(1.0)).yaw_rate, -0.6, 1e-12);
  ASSERT_EQ(write(pipe_fds[1], "e", 1), 1);  // a repeat extends the hold
  EXPECT_NEAR(keys.read(t0 + secondsToNs(1.4)).yaw_rate, -0.6, 1e-12);
  EXPECT_NEAR(keys.read(t0 + secondsToNs(1.8)).yaw_rate, -0.6, 1e-12);
  ASSERT_EQ(write(pipe_fds[1], "s ", 2), 2);  // back, then stop: all axes released
  EXPECT_TRUE(keys.read(t0 + secondsToNs(1.85)).isZero());
  keys.close();
  close(pipe_fds[0]);
  close(pipe_fds[1]);
}

TEST(BaseInput, AnUnknownSpecOrBadParametersAreNamed) {
  try {
    makeBaseInput("joystick", {});
    FAIL() << "accepted 'joystick'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'joystick'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(makeBaseInput("gamepad:/dev/input/event7", {})->name(), "gamepad /dev/input/event7");
  BaseInputParameters p;
  p.hold_s = 0.0;
  EXPECT_THROW(makeBaseInput("keyboard", p), std::invalid_argument);
  GamepadBaseInput missing("/nonexistent/event9", {});
  try {
    missing.open();
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/event9"), std::string::npos) << e.what();
  }
}

/// A robot standing still (base at (0, 0, 0.5), yaw 0, the end effector at (0.7, 0, 0.9)):
/// whatever moves the target in F_w is the operator's base command.
class StandingRobotLink final : public OperatorLink {
 public:
  explicit StandingRobotLink(SimClock& clock) : clock_(clock) {}
  void publishTarget(const TargetCommand& t) override { last = t; }
  bool takeWrench(WrenchSample&) override { return false; }
  bool takeRobotPose(RobotPoseSample& out) override {
    out.seq = ++seq_;
    out.received_ns = clock_.now();
    out.base_world = Transform{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, 0.5)};
    out.ee_world = Eigen::Vector3d(0.7, 0.0, 0.9);
    out.running = true;
    return true;
  }
  std::string describe() const override { return "standing"; }
  TargetCommand last;

 private:
  SimClock& clock_;
  std::uint64_t seq_ = 0;
};

/// The hand held still at x_h, clutched, for 3 s.
std::string heldHand(const Eigen::Vector3d& x_h) {
  const std::string path = ::testing::TempDir() + "base_command_hand.csv";
  std::ofstream out(path);
  out << "t,x,y,z,clutch\n";
  for (int k = 0; k <= 30; ++k) {
    out << k * 0.1 << ',' << x_h.x() << ',' << x_h.y() << ',' << x_h.z() << ",1\n";
  }
  return path;
}

HapticLoopParameters walkingLoop() {
  HapticLoopParameters p;
  p.walk = true;
  p.coupling.scale = 3.0;
  p.coupling.target_min_robot = Eigen::Vector3d::Constant(-10.0);
  p.coupling.target_max_robot = Eigen::Vector3d::Constant(10.0);
  p.rendering.scale = 0.15;
  p.rate_band = band();
  p.base_yaw_accel_rad_s2 = 1.5;
  return p;
}

TEST(BaseCommandLoop, TheHandInTheBandCarriesTheTargetAtTheBandsSpeedAndFeelsItsSpring) {
  SimClock clock;
  ReplayDevice device(clock, loadTrajectoryCsv(heldHand(Eigen::Vector3d(0.07, 0.0, 0.0))));
  StandingRobotLink link(clock);
  HapticLoop loop(clock, device, link, walkingLoop());
  device.open();
  loop.tick();
  clock.advance(1'000'000);
  const Eigen::Vector3d start = link.last.x_d_world;
  for (int k = 1; k <= 1000; ++k) {  // 1 s
    loop.tick();
    clock.advance(1'000'000);
  }
  // 1 cm into the 2 cm band: 0.2 m/s along +x, reached at 0.8 m/s^2 in 0.25 s, so the target has
  // gone 0.2 * 1 - 0.2 * 0.25 / 2 = 0.175 m ahead (one tick's step of the ramp is the tolerance).
  EXPECT_TRUE(loop.state().in_rate_band);
  EXPECT_NEAR(loop.state().base_command.velocity_robot.x(), 0.2, 1e-12);
  EXPECT_NEAR(link.last.x_d_world.x() - start.x(), 0.175, 3e-4);
  EXPECT_NEAR(link.last.x_d_world.y() - start.y(), 0.0, 1e-12);
  EXPECT_NEAR(link.last.x_d_world.z() - start.z(), 0.0, 1e-12);
  // The target's velocity is the carried motion (the hand is still): the robot's preview and its
  // augmented target see the target moving at the band's speed.
  EXPECT_LT((link.last.v_d_world - Eigen::Vector3d(0.2, 0.0, 0.0)).norm(), 1e-12);
  // The hand is held at r_in for the coupling: the target did not reach out by the band's 1 cm
  // (3 cm of target) on top of the base's motion: it sits where the first tick put it, carried.
  EXPECT_NEAR(start.x(), 0.7, 1e-12);
  // The spring: 200 N/m * 1 cm towards the centre, on the device (no robot force here).
  EXPECT_NEAR(loop.state().force_device.x(), -2.0, 1e-12);
  EXPECT_NEAR(loop.state().force_device.y(), 0.0, 1e-12);
  // Observers see the robot's force as rendered, without the band's local spring.
  EXPECT_TRUE(loop.state().rendered.force_world.isZero());
  EXPECT_TRUE(loop.state().rendered.passivity_cut_world.isZero());

  // Without walking the band does nothing: the target stays, no spring.
  HapticLoopParameters standing = walkingLoop();
  standing.walk = false;
  SimClock clock2;
  ReplayDevice device2(clock2, loadTrajectoryCsv(heldHand(Eigen::Vector3d(0.07, 0.0, 0.0))));
  StandingRobotLink link2(clock2);
  HapticLoop loop2(clock2, device2, link2, standing);
  device2.open();
  for (int k = 0; k <= 1000; ++k) {
    loop2.tick();
    clock2.advance(1'000'000);
  }
  EXPECT_NEAR(link2.last.x_d_world.x(), 0.7, 1e-12);
  EXPECT_TRUE(loop2.state().force_device.isZero());
  EXPECT_TRUE(loop2.state().base_command.isZero());
}

TEST(BaseCommandLoop, AKeyTurnsTheTargetAboutTheBaseAtTheRateLimitedYawRate) {
  BaseInputParameters keys_parameters;
  keys_parameters.max_yaw_rate_rad_s = 0.6;
  keys_parameters.hold_s = 0.6;
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  KeyboardBaseInput keys(keys_parameters, pipe_fds[0]);
  keys.open();
  SimClock clock;
  ReplayDevice device(clock, loadTrajectoryCsv(heldHand(Eigen::Vector3d::Zero())));
  StandingRobotLink link(clock);
  HapticLoop loop(clock, device, link, walkingLoop());
  loop.setBaseInput(&keys);
  device.open();
  loop.tick();
  clock.advance(1'000'000);
  const Eigen::Vector3d start = link.last.x_d_world;
  ASSERT_EQ(write(pipe_fds[1], "q", 1), 1);
  for (int k = 1; k <= 500; ++k) {  // 0.5 s, within the key's hold
    loop.tick();
    clock.advance(1'000'000);
  }
  // 0.6 rad/s reached at 1.5 rad/s^2 in 0.4 s: 0.6 * 0.5 - 0.6 * 0.4 / 2 = 0.18 rad turned,
  // about the base's vertical axis through (0, 0, 0.5).
  const double turned = 0.18;
  const Eigen::Vector3d pivot(0.0, 0.0, 0.5);
  const Eigen::Vector3d expected =
      pivot + Eigen::AngleAxisd(turned, Eigen::Vector3d::UnitZ()) * (start - pivot);
  EXPECT_NEAR(loop.state().base_command.yaw_rate, 0.6, 1e-12);
  EXPECT_FALSE(loop.state().in_rate_band);
  EXPECT_LT((link.last.x_d_world - expected).norm(), 0.7 * 1.5e-3);  // a tick's ramp step
  EXPECT_GT((link.last.x_d_world - start).norm(), 0.1);
  // Its velocity: the turn's, 0.6 rad/s about that axis.
  const Eigen::Vector3d turning = 0.6 * Eigen::Vector3d::UnitZ().cross(link.last.x_d_world - pivot);
  EXPECT_LT((link.last.v_d_world - turning).norm(), 1e-12);
  keys.close();
  close(pipe_fds[0]);
  close(pipe_fds[1]);
}

}  // namespace
}  // namespace tether
