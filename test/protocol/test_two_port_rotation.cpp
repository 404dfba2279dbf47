// The two-port passivity layer's rotational axes (protocol/two_port_passivity.hpp): the two ports'
// torque x rotation energies against each other, the robot's orientation target slowed to its
// budget exactly, the operator's torque cut only for a tick that would release more than it has,
// the packet's rotational half credited and checked like the translational one, and a delayed
// torsional wall whose channel never creates energy while the same loop without the layer bounces
// ever harder. With no torque and no rotation, the translational half is untouched.

#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/rotations.hpp"
#include "protocol/two_port_passivity.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

EnergyPacket packetWith(std::uint64_t session, std::uint64_t paired, double e, double e_rot) {
  EnergyPacket p;
  p.session = session;
  p.paired_session = paired;
  p.energy_in = {e, e, e};
  p.energy_rot_in = {e_rot, e_rot, e_rot};
  return p;
}

Eigen::Matrix3d rotZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

TEST(TwoPortRotation, OperatorAndRobotRotationalPortsMirrorEachOtherWithoutDelay) {
  TwoPortSettings s;
  s.reserve_j = 0.0;
  s.drift_gain_per_s = 0.0;
  s.drift_free_gain_per_s = 0.0;
  RobotPortPassivity robot(s, 21);
  OperatorPortPassivity op(s, 22);
  TimeNs now = 0;
  op.receive(packetWith(21, 22, 0.0, 0.0), now);
  robot.receive(packetWith(22, 21, 0.0, 0.0), now);
  now += 100 * kNsPerSecond;
  op.receive(packetWith(21, 22, 0.0, 1e4), now);
  robot.receive(packetWith(22, 21, 0.0, 1e4), now);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  robot.updateRotation(R, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1e-3);
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d tau(0.5 * u(rng), 0.3 * u(rng), 0.2 * u(rng));
    const Eigen::Vector3d dtheta(1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng));
    R = so3Exp(dtheta) * R;
    const Eigen::Vector3d rendered = op.updateRotation(tau, dtheta, 1e-3);
    ASSERT_EQ(rendered, tau) << n;  // plenty of budget: the torque passes untouched
    const RobotRotationTick tick = robot.updateRotation(R, Eigen::Vector3d::Zero(), tau, 1e-3);
    ASSERT_FALSE(tick.limited) << n;
    ASSERT_LT((tick.R - R).norm(), 1e-12) << n;  // the applied orientation is the operator's
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(op.rotationEnergy().in()(i), robot.rotationEnergy().out()(i), 1e-9) << i;
    EXPECT_NEAR(op.rotationEnergy().out()(i), robot.rotationEnergy().in()(i), 1e-9) << i;
    EXPECT_GT(op.rotationEnergy().in()(i), 0.01);
    // The translational half saw nothing.
    EXPECT_EQ(op.energy().in()(i) + op.energy().out()(i), 0.0);
    EXPECT_EQ(robot.energy().in()(i) + robot.energy().out()(i), 0.0);
  }
  const EnergyPacket p = robot.packet();
  EXPECT_EQ(p.energy_rot_out[2], robot.rotationEnergy().out()(2));
  EXPECT_EQ(p.energy_rot_in[0], robot.rotationEnergy().advertised()(0));
  EXPECT_EQ(p.energy_out[0], 0.0);
}

TEST(TwoPortRotation, TheRobotTurnsItsOrientationAgainstTheTorqueOnlyAsFarAsItsBudget) {
  // A twist of 1 rad/s about z against a resisting torque of 2 N m: 2 mJ a tick. With a reserve of
  // 10 mJ and nothing credited, the applied orientation turns 10 mJ / 2 N m = 5 mrad and stops;
  // the operator's target goes on (the drift), and no drift compensation may pay against the
  // torque either.
  TwoPortSettings s = robotTwoPortDefaults();
  s.reserve_j = 0.01;
  RobotPortPassivity robot(s, 5);
  robot.receive(packetWith(6, 5, 0.0, 0.0), 0);
  const Eigen::Vector3d tau(0.0, 0.0, -2.0);
  const double dt = 1e-3;
  bool limited = false;
  RobotRotationTick tick;
  for (int n = 0; n <= 100; ++n) {
    const double angle = n * dt;  // the operator's target, 1 rad/s
    tick = robot.updateRotation(rotZ(angle), Eigen::Vector3d(0, 0, 1.0), tau, dt);
    limited = limited || tick.limited;
  }
  EXPECT_TRUE(limited);
  const Eigen::Vector3d applied = so3Log(tick.R);
  EXPECT_NEAR(applied.z(), 0.005, 1e-9);
  EXPECT_NEAR(applied.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(robot.rotationEnergy().out()(2), 0.01, 1e-12);
  EXPECT_NEAR(tick.drift.z(), 0.1 - 0.005, 1e-9);
  EXPECT_NEAR(tick.omega.z(), 0.0, 1e-9);  // cut to nothing once the budget is spent
  EXPECT_EQ(robot.energy().out()(2), 0.0);

  // Rotating back (along the torque: the environment gives energy back) is free and fills the
  // budget; the drift then closes toward the operator's target at the contact's speed cap.
  RobotPortPassivity back(s, 7);
  back.receive(packetWith(8, 7, 0.0, 0.0), 0);
  back.updateRotation(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), tau, dt);
  const RobotRotationTick b =
      back.updateRotation(rotZ(-0.001), Eigen::Vector3d(0, 0, -1.0), tau, dt);
  EXPECT_FALSE(b.limited);
  EXPECT_NEAR(so3Log(b.R).z(), -0.001, 1e-12);
  EXPECT_NEAR(back.rotationEnergy().in()(2), 0.002, 1e-12);
}

TEST(TwoPortRotation, AHeldTorqueIsRenderedInFullAndAGiveIsCutForThatTickOnly) {
  TwoPortSettings s;
  s.reserve_j = 0.0;
  s.rotation_damping_nms_per_rad = 0.0;  // the cut alone
  OperatorPortPassivity op(s, 31, 1.0, 1.0);
  op.receive(packetWith(32, 31, 0.0, 0.0), 0);
  const Eigen::Vector3d tau(0.0, 0.0, -0.3);
  for (int n = 0; n < 1000; ++n) {
    ASSERT_EQ(op.updateRotation(tau, Eigen::Vector3d::Zero(), 1e-3), tau) << n;
  }
  // The hand gives along the torque with nothing to release: cut on z for one tick.
  const Eigen::Vector3d give(0.0, 0.0, -1e-4);
  EXPECT_DOUBLE_EQ(op.updateRotation(tau, give, 1e-3).z(), 0.0);
  EXPECT_EQ(op.updateRotation(tau, Eigen::Vector3d::Zero(), 1e-3), tau);
  EXPECT_EQ(op.rotationLimitedTicks(), 1u);
  EXPECT_EQ(op.limitedTicks(), 0u);  // the force's count is its own
  // With a credit of 1 mJ on z, a give of 1 mrad against 0.3 N m (0.3 mJ) passes.
  op.receive(packetWith(32, 31, 0.0, 1e-3), 10 * kNsPerSecond);
  EXPECT_EQ(op.updateRotation(tau, Eigen::Vector3d(0, 0, -1e-3), 1e-3), tau);
  EXPECT_NEAR(op.rotationEnergy().out()(2), 0.3e-3, 1e-15);
}

TEST(TwoPortRotation, TheRotationalHalfIsCreditedCappedAndCheckedLikeTheTranslational) {
  PeerEnergy peer(1, 2.0);  // 2 W per axis
  EXPECT_EQ(peer.receive(packetWith(9, 1, 0.0, 0.0), 0), EnergyCredit::kNewPeer);
  EnergyPacket p = packetWith(9, 1, 0.5, 0.0);
  p.energy_rot_in = {0.1, 5.0, 0.0};
  EXPECT_EQ(peer.receive(p, kNsPerSecond), EnergyCredit::kCapped);  // 5 J in 1 s over 2 W
  EXPECT_DOUBLE_EQ(peer.creditedRotation()(0), 0.1);
  EXPECT_DOUBLE_EQ(peer.creditedRotation()(1), 2.0);
  EXPECT_DOUBLE_EQ(peer.credited()(0), 0.5);
  p.energy_rot_in[2] = -1.0;
  EXPECT_EQ(peer.receive(p, 2 * kNsPerSecond), EnergyCredit::kMalformed);
  p.energy_rot_in[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(peer.receive(p, 2 * kNsPerSecond), EnergyCredit::kMalformed);
  EXPECT_EQ(peer.malformed(), 2u);
  EXPECT_DOUBLE_EQ(peer.creditedRotation()(1), 2.0);  // the malformed packets credited nothing
  // A new peer starts from nothing on both halves.
  EXPECT_EQ(peer.receive(packetWith(10, 1, 0.0, 0.0), 3 * kNsPerSecond), EnergyCredit::kNewPeer);
  EXPECT_EQ(peer.creditedRotation().sum() + peer.credited().sum(), 0.0);
}

// ---- a delayed torsional wall ----

struct TwistRun {
  int separations = 0;
  double max_torque_first = 0.0, max_torque_last = 0.0;  // |tau_e| peaks, first and last 4 s
  double min_port_margin = std::numeric_limits<double>::infinity();
  double min_channel_energy = std::numeric_limits<double>::infinity();
  double peak_angle = 0.0;  // the hand's largest angle
};

struct Flight {
  TimeNs due;
  double value;
  EnergyPacket energy;
};

/// About z: a hand (inertia-spring-damper turned toward a goal 0.05 rad beyond a torsional wall
/// at 0) holds the operator's end, its angle the orientation target; the robot (an inertia on a
/// PD to its applied orientation) meets the wall (1e4 N m/rad); both ways delayed. 1 kHz.
TwistRun runTwist(double delay_s, bool two_port, double seconds = 12.0) {
  TwoPortSettings s;
  RobotPortPassivity robot(s, 101);
  OperatorPortPassivity op(s, 202, 1.0, 1.0);
  const double dt = 1e-3;
  const auto delay = static_cast<TimeNs>(delay_s * 1e9);
  std::deque<Flight> up, down;
  const double I_h = 2.0, k_h = 200.0, b_h = 5.0, goal = 0.05;
  double th_h = -0.05, w_h = 0.0, th_prev_h = th_h;
  const double I_r = 1.0, k_r = 2000.0, d_r = 60.0, k_w = 1e4, b_w = 20.0;
  double th_r = -0.05, w_r = 0.0;
  double th_md = th_h, tau_wanted = 0.0, tau_e = 0.0;
  bool touched = false, apart = true;
  TwistRun run;
  const int steps = static_cast<int>(seconds / dt);
  for (int n = 0; n < steps; ++n) {
    const TimeNs now = n * kMs;
    while (!down.empty() && down.front().due <= now) {
      tau_wanted = down.front().value;
      if (two_port) op.receive(down.front().energy, now);
      down.pop_front();
    }
    while (!up.empty() && up.front().due <= now) {
      th_md = up.front().value;
      if (two_port) robot.receive(up.front().energy, now);
      up.pop_front();
    }
    const double dth_h = th_h - th_prev_h;
    th_prev_h = th_h;
    double tau_hand = tau_wanted;
    if (two_port) {
      tau_hand =
          op.updateRotation(Eigen::Vector3d(0, 0, tau_wanted), Eigen::Vector3d(0, 0, dth_h), dt)
              .z();
    }
    w_h += (k_h * (goal - th_h) - b_h * w_h + tau_hand) / I_h * dt;
    th_h += w_h * dt;
    up.push_back({now + delay, th_h, op.packet()});
    double th_cmd = th_md;
    if (two_port) {
      th_cmd = so3Log(robot
                          .updateRotation(rotZ(th_md), Eigen::Vector3d::Zero(),
                                          Eigen::Vector3d(0, 0, tau_e), dt)
                          .R)
                   .z();
    }
    w_r += (k_r * (th_cmd - th_r) - d_r * w_r + tau_e) / I_r * dt;
    th_r += w_r * dt;
    tau_e = th_r > 0 ? -std::max(0.0, k_w * th_r + b_w * w_r) : 0.0;
    if (th_r > 0) {
      touched = true;
      apart = false;
    } else if (touched && !apart) {
      apart = true;
      ++run.separations;
    }
    down.push_back({now + delay, tau_e, robot.packet()});
    const double t = n * dt;
    if (t >= 1.0 && t < 5.0) run.max_torque_first = std::max(run.max_torque_first, -tau_e);
    if (t >= seconds - 4.0) run.max_torque_last = std::max(run.max_torque_last, -tau_e);
    run.peak_angle = std::max(run.peak_angle, std::abs(th_h));
    if (two_port) {
      const PortEnergy& r = robot.rotationEnergy();
      const PortEnergy& o = op.rotationEnergy();
      const double rob =
          robot.peer().creditedRotation()(2) + r.kept()(2) + s.reserve_j - r.out()(2);
      const double opm = op.peer().creditedRotation()(2) + o.kept()(2) + s.reserve_j - o.out()(2);
      run.min_port_margin = std::min({run.min_port_margin, rob, opm});
      run.min_channel_energy =
          std::min(run.min_channel_energy,
                   o.in()(2) + r.in()(2) + 2 * s.reserve_j - o.out()(2) - r.out()(2));
    }
  }
  return run;
}

TEST(TwoPortRotation, ADelayedTorsionalWallStaysPassiveWithTheLayerAndBouncesWithoutIt) {
  const TwistRun off = runTwist(0.05, false);
  EXPECT_GE(off.separations, 5);
  EXPECT_GT(off.max_torque_last, 1e3 * off.max_torque_first);
  const TwistRun on = runTwist(0.05, true);
  EXPECT_GE(on.min_port_margin, -1e-9);
  EXPECT_GE(on.min_channel_energy, -1e-9);
  EXPECT_LT(on.peak_angle, 0.12);
  EXPECT_LT(std::max(on.max_torque_first, on.max_torque_last), 100.0);
}

}  // namespace
}  // namespace tether
