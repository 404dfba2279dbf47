// The robot server in lockstep on the in-process simulator: standing, reaching, following,
// holding, rejecting, recovering. Every figure is the simulator's ground truth.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/model/kinematics.hpp"
#include "test/server/server_test_util.hpp"

namespace tether {
namespace {

using test::LockstepRig;
using test::serverSettingsFor;

std::vector<Eigen::Vector3d> footPositions(const SimWorld& world) {
  std::vector<Eigen::Vector3d> out;
  for (const std::string& foot : world.settings().foot_links) {
    out.push_back(world.linkPose(foot).translation);
  }
  return out;
}

TEST(ServerLockstep, QuadrupedStandsThirtySecondsUnderAZeroCommand) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(1.0);  // the first policy arrives, the stance settles
  const Eigen::Vector3d base0 = rig.world().state().base_pose_world.translation;
  const std::vector<Eigen::Vector3d> feet0 = footPositions(rig.world());
  const Eigen::Vector3d ee0 = rig.eePosition();
  double max_drift = 0.0, max_slip = 0.0;
  rig.run(30.0, {}, [&] {
    if (rig.server().counters().ticks % 40 != 0) return;
    max_drift =
        std::max(max_drift, (rig.world().state().base_pose_world.translation - base0).norm());
    const auto feet = footPositions(rig.world());
    for (std::size_t k = 0; k < feet.size(); ++k) {
      max_slip = std::max(max_slip, (feet[k] - feet0[k]).head<2>().norm());
    }
  });
  std::printf("stand 30 s: base drift %.4f m, foot slip %.5f m, ee moved %.4f m\n", max_drift,
              max_slip, (rig.eePosition() - ee0).norm());
  EXPECT_LT(max_drift, 0.01);
  EXPECT_LT(max_slip, 0.002);
  EXPECT_LT((rig.eePosition() - ee0).norm(), 0.01);
  const ServerCounters c = rig.server().counters();
  EXPECT_EQ(c.dampings, 0u);
  EXPECT_EQ(c.qp_failures, 0u);
  EXPECT_EQ(rig.server().mode(), ServerMode::kHold);     // no operator: x_d frozen
  EXPECT_GT(rig.server().mpc()->numPublished(), 1500u);  // about 66 Hz for 31 s
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

std::string fmt(const Eigen::Vector3d& v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "[%.4f, %.4f, %.4f]", v.x(), v.y(), v.z());
  return buf;
}

/// Streams a fixed target every tick (as a 1 kHz operator would, sampled at the WBC rate).
auto staticTarget(LockstepRig& rig, const Eigen::Vector3d& x) {
  return [&rig, x](double) {
    rig.send(x, Eigen::Vector3d::Zero());
  };
}

/// Runs `seconds` streaming x and returns the spread (max - min, per axis, max) of the
/// end-effector over the last `window` seconds and the final error.
struct ReachResult {
  double final_error = 0.0;
  double spread = 0.0;
};
ReachResult reach(LockstepRig& rig, const Eigen::Vector3d& x, double seconds, double window) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  const double t_window = rig.now() + seconds - window;
  rig.run(seconds, staticTarget(rig, x), [&] {
    if (rig.now() < t_window) return;
    const Eigen::Vector3d p = rig.eePosition();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  });
  const TickRecord& tick = rig.server().lastTick();
  std::printf("  target %s, reference %s, measured (server) %s, true %s\n", fmt(x).c_str(),
              fmt(tick.ee_reference).c_str(), fmt(tick.ee_position).c_str(),
              fmt(rig.eePosition()).c_str());
  return {(rig.eePosition() - x).norm(), (hi - lo).maxCoeff()};
}

TEST(ServerLockstep, QuadrupedReachesAStaticTargetTwentyCentimetresAway) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(0.5);
  const Eigen::Vector3d x = rig.eePosition() + Eigen::Vector3d(0.0, 0.12, -0.16);
  const ReachResult r = reach(rig, x, 4.0, 1.0);
  std::printf("quadruped reach 0.2 m: final error %.4f m, spread over the last 1 s %.4f m\n",
              r.final_error, r.spread);
  EXPECT_LT(r.final_error, 0.01);
  EXPECT_LT(r.spread, 0.002);
  EXPECT_EQ(rig.server().mode(), ServerMode::kRunning);
  EXPECT_EQ(rig.server().counters().qp_failures, 0u);
}

TEST(ServerLockstep, ArmReachesAStaticTargetTwentyCentimetresAway) {
  LockstepRig rig(serverSettingsFor(test::kArmUrdf));
  rig.run(0.5);
  const Eigen::Vector3d x = rig.eePosition() + Eigen::Vector3d(0.0, 0.12, -0.16);
  const ReachResult r = reach(rig, x, 4.0, 1.0);
  std::printf("arm reach 0.2 m: final error %.4f m, spread over the last 1 s %.4f m\n",
              r.final_error, r.spread);
  EXPECT_LT(r.final_error, 0.01);
  EXPECT_LT(r.spread, 0.002);
  EXPECT_EQ(rig.server().counters().qp_failures, 0u);
}

TEST(ServerLockstep, QuadrupedFollowsAMovingTarget) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(0.5);
  const Eigen::Vector3d center = rig.eePosition();
  const double radius = 0.08, omega = 2.0 * M_PI * 0.25;
  const double t0 = rig.now();
  auto circle = [&](double t) {
    const double s = omega * (t - t0);
    rig.send(center + radius * Eigen::Vector3d(0.0, std::sin(s), 1.0 - std::cos(s)),
             radius * omega * Eigen::Vector3d(0.0, std::cos(s), std::sin(s)));
  };
  std::vector<double> errors;
  rig.run(6.0, circle, [&] {
    if (rig.now() - t0 < 2.0) return;
    errors.push_back((rig.eePosition() - rig.server().lastTick().x_d).norm());
  });
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], max = errors.back();
  std::printf("circle r = %.2f m at 0.25 Hz: tracking error median %.4f m, max %.4f m\n", radius,
              median, max);
  EXPECT_LT(median, 0.02);
  EXPECT_LT(max, 0.04);
}

TEST(ServerLockstep, CutStreamHoldsWithinTheDeadlineAndThenStaysPut) {
  ServerSettings settings = serverSettingsFor(test::kQuadrupedUrdf);
  LockstepRig rig(settings);
  rig.run(0.5);
  const Eigen::Vector3d start = rig.eePosition();
  const Eigen::Vector3d velocity(0.0, 0.1, 0.0);
  const double t0 = rig.now();
  rig.run(2.0, [&](double t) { rig.send(start + (t - t0) * velocity, velocity); });
  ASSERT_EQ(rig.server().mode(), ServerMode::kRunning);
  const double t_cut = rig.now();
  double t_hold = -1.0;
  Eigen::Vector3d at_hold = Eigen::Vector3d::Zero();
  rig.run(3.0, {}, [&] {
    if (t_hold < 0.0 && rig.server().mode() == ServerMode::kHold) {
      t_hold = rig.now();
      at_hold = rig.eePosition();
    }
  });
  ASSERT_GT(t_hold, 0.0) << "never held";
  const double moved = (rig.eePosition() - at_hold).norm();
  std::printf("stream cut: hold after %.1f ms (deadline %.0f ms), then moved %.4f m\n",
              (t_hold - t_cut) * 1e3, settings.safety.target_deadline_s * 1e3, moved);
  EXPECT_LE(t_hold - t_cut, settings.safety.target_deadline_s + 0.05);
  EXPECT_GE(t_hold - t_cut, settings.safety.target_deadline_s - 1e-9);
  EXPECT_LT(moved, 0.01);
  EXPECT_EQ(rig.server().lastTick().hold_reason, HoldReason::kTargetSilent);
  EXPECT_EQ(rig.server().counters().holds, 2u);  // no operator at start, then the cut

  // The operator comes back: the target blends in and is followed again.
  const Eigen::Vector3d back = at_hold + Eigen::Vector3d(0.0, 0.0, -0.05);
  const ReachResult r = reach(rig, back, 3.0, 0.5);
  EXPECT_EQ(rig.server().mode(), ServerMode::kRunning);
  EXPECT_LT(r.final_error, 0.01);
}

TEST(ServerLockstep, ClutchReleaseHolds) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(0.5);
  const Eigen::Vector3d x0 = rig.eePosition();
  rig.run(1.0, staticTarget(rig, x0));
  ASSERT_EQ(rig.server().mode(), ServerMode::kRunning);
  // Clutch released: the target is ignored even though it streams on, far away.
  const Eigen::Vector3d far = x0 + Eigen::Vector3d(0.0, 0.2, 0.0);
  rig.run(2.0, [&](double) { rig.send(far, Eigen::Vector3d::Zero(), false); });
  EXPECT_EQ(rig.server().mode(), ServerMode::kHold);
  EXPECT_EQ(rig.server().lastTick().hold_reason, HoldReason::kClutchReleased);
  EXPECT_LT((rig.eePosition() - x0).norm(), 0.01);
}

TEST(ServerLockstep, InvalidTargetsAreRejectedByKindAndNeverApplied) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(0.3);
  const Eigen::Vector3d x0 = rig.eePosition();
  rig.run(0.5, staticTarget(rig, x0));
  const std::uint64_t applied = rig.server().lastTick().applied_target_seq;
  ASSERT_GT(applied, 0u);
  TeleopServer& server = rig.server();
  const TimeNs now = rig.clock().now();
  tether_TeleopTarget t = rig.target(x0 + Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d::Zero());
  t.x_d[1] = std::nan("");
  EXPECT_FALSE(server.receiveTarget(t, now));
  t = rig.target(x0, Eigen::Vector3d::Zero());
  t.v_d[2] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(server.receiveTarget(t, now));
  t = rig.target(Eigen::Vector3d(100.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(server.receiveTarget(t, now));  // beyond the protocol's bound on |x_d|
  t = rig.target(x0, Eigen::Vector3d::Zero());
  t.stamp_ns = now - 500'000'000;  // half a second old
  EXPECT_FALSE(server.receiveTarget(t, now));
  t = rig.target(x0, Eigen::Vector3d::Zero());
  t.stamp_ns = now + 100'000'000;  // from the future
  EXPECT_FALSE(server.receiveTarget(t, now));
  t = rig.target(x0 + Eigen::Vector3d(0.0, 0.1, 0.0), Eigen::Vector3d::Zero());
  ASSERT_TRUE(server.receiveTarget(t, now));
  EXPECT_FALSE(server.receiveTarget(t, now));  // the same sequence number again
  tether_TeleopTarget older = t;
  older.seq -= 1;
  older.x_d[1] += 0.1;
  EXPECT_FALSE(server.receiveTarget(older, now));  // behind the newest
  const RejectCounts r = server.targetRejects();
  EXPECT_EQ(r[RejectReason::kNotANumber], 1u);
  EXPECT_EQ(r[RejectReason::kInfinite], 1u);
  EXPECT_EQ(r[RejectReason::kOutOfBounds], 1u);
  EXPECT_EQ(r[RejectReason::kStale], 1u);
  EXPECT_EQ(r[RejectReason::kFuture], 1u);
  EXPECT_EQ(r[RejectReason::kDuplicate], 1u);
  EXPECT_EQ(r[RejectReason::kReordered], 1u);
  EXPECT_EQ(r.total(), 7u);
  rig.run(0.01);
  // Only the valid one was applied.
  EXPECT_EQ(server.lastTick().applied_target_seq, t.seq);
  EXPECT_NEAR(server.lastTick().x_d.y(), x0.y() + 0.1, 1e-9);
}

TEST(ServerLockstep, TargetsOnAnotherClockAreJudgedThroughTheOperatorClockEstimate) {
  // The operator's clock runs 3600 s ahead; 250 us each way. Every target echoes the server's last
  // wrench as the operator would have received it.
  constexpr TimeNs kOffset = 3600 * kNsPerSecond;
  constexpr TimeNs kOneWay = 250'000;
  LockstepRig rig(serverSettingsFor(test::kArmUrdf));
  TeleopServer& server = rig.server();
  server.judgeTargetsWithOperatorClock();
  rig.run(0.3);
  const Eigen::Vector3d x0 = rig.eePosition();
  auto fromOperator = [&](const Eigen::Vector3d& x_d, TimeNs age) {
    const TimeNs now = rig.clock().now();
    tether_TeleopTarget t = rig.target(x_d, Eigen::Vector3d::Zero());
    t.stamp_ns = now - kOneWay - age + kOffset;
    const tether_WrenchFeedback& w = server.wrench();
    t.echo_wrench_seq = w.seq;
    t.echo_wrench_stamp_ns = w.stamp_ns;
    t.echo_wrench_received_ns = w.stamp_ns + kOneWay + kOffset;
    return t;
  };
  // Before any estimate: judged by arrival, accepted although 3600 s "in the future".
  ASSERT_TRUE(server.receiveTarget(fromOperator(x0, 0), rig.clock().now()));
  std::uint64_t sent = 1, accepted = 1;
  rig.run(1.0, [&](double) {
    ++sent;
    accepted += server.receiveTarget(fromOperator(x0, 0), rig.clock().now()) ? 1 : 0;
  });
  EXPECT_EQ(accepted, sent);
  EXPECT_EQ(server.mode(), ServerMode::kRunning);
  tether_RobotStatus status{};
  server.fillStatus(status);
  ASSERT_TRUE(status.operator_clock.synchronized);
  std::printf("operator clock: offset %.9f s +- %.3f ms, rtt %.3f ms; one-way latency %.3f ms\n",
              status.operator_clock.offset_s, status.operator_clock.uncertainty_s * 1e3,
              status.operator_clock.rtt_s * 1e3, status.target_link.latency_mean_s * 1e3);
  EXPECT_NEAR(status.operator_clock.offset_s, 3600.0, 1e-6);  // symmetric: no bias
  EXPECT_NEAR(status.operator_clock.rtt_s, 2 * kOneWay * 1e-9, 1e-7);
  EXPECT_GE(status.operator_clock.uncertainty_s, kOneWay * 1e-9 - 1e-7);  // >= rtt / 2
  // The one-way latency from the same estimate, not "-3600 s".
  EXPECT_NEAR(status.target_link.latency_mean_s, kOneWay * 1e-9, 2e-6);
  EXPECT_NEAR(status.target_link.rtt_mean_s, 2 * kOneWay * 1e-9, 1e-7);
  // In the server's clock now: 300 ms old is stale, 100 ms ahead is future.
  EXPECT_FALSE(server.receiveTarget(fromOperator(x0, 300'000'000), rig.clock().now()));
  EXPECT_FALSE(server.receiveTarget(fromOperator(x0, -100'000'000), rig.clock().now()));
  EXPECT_EQ(server.targetRejects()[RejectReason::kStale], 1u);
  EXPECT_EQ(server.targetRejects()[RejectReason::kFuture], 1u);
  // An echo of a wrench this server never sent is counted and not used for the clock.
  tether_TeleopTarget forged = fromOperator(x0, 0);
  forged.echo_wrench_stamp_ns -= 1'000'000;
  forged.echo_wrench_received_ns += 5'000'000;
  EXPECT_TRUE(server.receiveTarget(forged, rig.clock().now()));  // the target itself is fine
  EXPECT_EQ(server.forgedEchoes(), 1u);
  server.fillStatus(status);
  EXPECT_NEAR(status.operator_clock.offset_s, 3600.0, 1e-6);
}

TEST(ServerLockstep, TargetsOutsideTheWorkspaceAreClampedAndCounted) {
  ServerSettings settings = serverSettingsFor(test::kQuadrupedUrdf);
  settings.safety.workspace_max_robot = Eigen::Vector3d(0.9, 0.3, 1.0);
  LockstepRig rig(settings);
  rig.run(0.3);
  const Eigen::Vector3d base = rig.world().state().base_pose_world.translation;
  const Eigen::Vector3d far = base + Eigen::Vector3d(0.6, 1.0, 0.3);  // y beyond 0.3
  // Past the resume blend (0.5 s) from the start-up hold.
  rig.run(1.0, [&](double) { rig.send(far, Eigen::Vector3d(0.0, 0.5, 0.0)); });
  const TickRecord& tick = rig.server().lastTick();
  EXPECT_GT(rig.server().counters().targets_clamped, 0u);
  // In the robot's yaw frame at that tick: on the box's y face, x kept, no velocity outwards.
  const Eigen::Matrix3d R_yaw =
      Eigen::AngleAxisd(tick.base_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d x_r = R_yaw.transpose() * (tick.x_d - tick.base_position);
  const Eigen::Vector3d v_r = R_yaw.transpose() * tick.v_d;
  EXPECT_NEAR(x_r.y(), 0.3, 1e-9);
  EXPECT_LT(x_r.x(), 0.9 + 1e-9);
  EXPECT_NEAR(v_r.y(), 0.0, 1e-12);
}

TEST(ServerLockstep, SolverFailuresKeepTheLastPolicyThenHoldThePostureAndRecover) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(0.5);
  const Eigen::Vector3d x = rig.eePosition() + Eigen::Vector3d(0.0, 0.0, -0.05);
  rig.run(1.5, staticTarget(rig, x));
  ASSERT_EQ(rig.server().mode(), ServerMode::kRunning);
  // A few failed solves: the last good policy carries on inside its horizon.
  rig.server().injectMpcFaults(5);
  bool left_running = false;
  rig.run(0.5, staticTarget(rig, x),
          [&] { left_running = left_running || rig.server().mode() != ServerMode::kRunning; });
  EXPECT_FALSE(left_running);
  EXPECT_EQ(rig.server().counters().injected_faults, 5u);
  EXPECT_EQ(rig.server().counters().posture_holds, 1u);  // only the start-up's
  EXPECT_GE(rig.server().mpc()->numFailures(), 5u);
  // Failures for longer than the horizon (1 s): posture hold, then the MPC comes back.
  rig.server().injectMpcFaults(100);  // 100 x 15 ms
  bool held = false;
  double max_move = 0.0;
  const Eigen::Vector3d before = rig.eePosition();
  rig.run(2.5, staticTarget(rig, x), [&] {
    held = held || rig.server().mode() == ServerMode::kPostureHold;
    max_move = std::max(max_move, (rig.eePosition() - before).norm());
  });
  EXPECT_TRUE(held);
  EXPECT_EQ(rig.server().counters().posture_holds, 2u);
  EXPECT_LT(max_move, 0.02);
  const ReachResult r = reach(rig, x, 1.0, 0.3);
  EXPECT_EQ(rig.server().mode(), ServerMode::kRunning);
  EXPECT_LT(r.final_error, 0.01);
  EXPECT_EQ(rig.server().counters().dampings, 0u);
}

TEST(ServerLockstep, ANonFiniteStateNeverReachesTheTorquesAndEstopDamps) {
  ServerSettings settings = serverSettingsFor(test::kQuadrupedUrdf);
  settings.safety.stop = StopBehaviour::kDamping;  // the e-stop below damps (the safe stop:
                                                   // test/server/test_safe_stop.cpp)
  LockstepRig rig(settings);
  rig.run(0.5);
  auto commandFinite = [&] {
    const JointCommandSample& c = rig.interface().lastCommand();
    for (int j = 0; j < c.numJoints(); ++j) {
      if (!std::isfinite(c.tau_ff(j)) || !std::isfinite(c.q_ref(j)) ||
          !std::isfinite(c.dq_ref(j)) || !std::isfinite(c.kp(j)) || !std::isfinite(c.kd(j))) {
        return false;
      }
    }
    return c.numJoints() == 18;
  };
  rig.interface().setCorrupt(true);
  bool all_finite = true;
  rig.run(0.05, {}, [&] { all_finite = all_finite && commandFinite(); });
  EXPECT_TRUE(all_finite);
  EXPECT_EQ(rig.server().mode(), ServerMode::kDamping);
  const JointCommandSample& damping = rig.interface().lastCommand();
  for (int j = 0; j < 18; ++j) {
    EXPECT_EQ(damping.tau_ff(j), 0.0);
    EXPECT_EQ(damping.kp(j), 0.0);
    EXPECT_GT(damping.kd(j), 0.0);
  }
  // The fault latches until cleared, even once the state is fine again.
  rig.interface().setCorrupt(false);
  rig.run(0.05);
  EXPECT_EQ(rig.server().mode(), ServerMode::kDamping);
  rig.server().clearFault();
  rig.run(0.5);
  EXPECT_NE(rig.server().mode(), ServerMode::kDamping);
  // E-stop: damping while engaged, released by itself.
  rig.server().setEstop(true);
  rig.run(0.05);
  EXPECT_EQ(rig.server().mode(), ServerMode::kDamping);
  EXPECT_EQ(rig.interface().lastCommand().kp(0), 0.0);
  rig.server().setEstop(false);
  rig.run(0.5);
  EXPECT_NE(rig.server().mode(), ServerMode::kDamping);
  EXPECT_EQ(rig.server().counters().dampings, 2u);
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

TEST(ServerLockstep, QuadrupedTrotsInPlaceHoldingTheEndEffector) {
  ServerSettings settings = serverSettingsFor(test::kQuadrupedUrdf);
  settings.teleop.legged.gait.type = GaitType::kTrot;
  settings.teleop.legged.gait.start_time = 2.0;  // on the server clock (the rig starts at 1 s)
  LockstepRig rig(settings);
  rig.run(0.5);
  const Eigen::Vector3d x = rig.eePosition();
  const Eigen::Vector3d base0 = rig.world().state().base_pose_world.translation;
  const std::vector<Eigen::Vector3d> feet0 = footPositions(rig.world());
  double max_ee = 0.0, max_height = 0.0, max_base_xy = 0.0, max_lift = 0.0, max_slip = 0.0;
  double max_tilt = 0.0, max_tracking = 0.0;
  int touchdowns = 0;
  std::vector<bool> was_contact(feet0.size(), true);
  rig.run(6.0, staticTarget(rig, x), [&] {
    if (rig.now() < 2.0) return;
    const SimState& state = rig.world().state();
    const Eigen::Vector3d base = state.base_pose_world.translation;
    max_ee = std::max(max_ee, (rig.eePosition() - x).norm());
    max_height = std::max(max_height, std::abs(base.z() - base0.z()));
    // The WBC against the base height the MPC's plan asks of it this tick.
    max_tracking = std::max(max_tracking, std::abs(base.z() - rig.server().wbcReference().q(2)));
    max_base_xy = std::max(max_base_xy, (base - base0).head<2>().norm());
    const Eigen::Vector3d z_base = state.base_pose_world.rotation.col(2);
    max_tilt = std::max(max_tilt, std::acos(std::clamp(z_base.z(), -1.0, 1.0)));
    const auto feet = footPositions(rig.world());
    for (std::size_t k = 0; k < feet.size(); ++k) {
      max_lift = std::max(max_lift, feet[k].z() - feet0[k].z());
      const bool contact = state.feet[k].in_contact;
      // Where a foot stands (in contact) against where it stood before the trot.
      if (contact) max_slip = std::max(max_slip, (feet[k] - feet0[k]).head<2>().norm());
      if (contact && !was_contact[k]) ++touchdowns;
      was_contact[k] = contact;
    }
  });
  std::printf(
      "trot in place 5 s (period %.2f s, duty %.2f, swing %.3f m): end-effector within %.4f m of "
      "its static target, base height within %.4f m, base horizontally within %.4f m, tilt up to "
      "%.3f rad, feet lifted up to %.4f m, standing feet within %.4f m of where they stood, %d "
      "touch-downs; the base within %.4f m of the height the WBC is asked for\n",
      settings.teleop.legged.gait.period, settings.teleop.legged.gait.duty,
      settings.teleop.legged.gait.swing_height, max_ee, max_height, max_base_xy, max_tilt, max_lift,
      max_slip, touchdowns, max_tracking);
  const ServerCounters c = rig.server().counters();
  EXPECT_EQ(c.dampings, 0u);
  EXPECT_EQ(c.qp_failures, 0u);
  // Measured: end-effector 1.7 cm, base height 1.7 cm (the MPC's plan sinks; the WBC tracks it to
  // 0.9 mm), base 4 mm horizontally, standing feet 3.5 mm, lift 5.1 cm, tilt 0.088 rad (the
  // MPC plans the roll of the diagonal support).
  EXPECT_LT(max_ee, 0.025);
  EXPECT_LT(max_height, 0.025);
  EXPECT_LT(max_base_xy, 0.015);
  EXPECT_LT(max_slip, 0.01);
  EXPECT_GT(max_lift, 0.8 * settings.teleop.legged.gait.swing_height);
  EXPECT_LT(max_lift, 1.3 * settings.teleop.legged.gait.swing_height);
  EXPECT_LT(max_tilt, 0.15);
  EXPECT_LT(max_tracking, 0.003);
  // Every foot stepped: 5 s of trot is about 7 cycles, each foot lands once per cycle.
  EXPECT_GE(touchdowns, 4 * 6);
}

/// A steady push on the end-effector: a soft wall 3 cm ahead of it and a target 5 cm beyond the
/// wall's face (the contact experiment's geometry), with the WBC's external wrench on or off.
struct PushResult {
  double force = 0.0;            // N, mean |F| at the sensor over the last second
  double ee_error = 0.0;         // m, mean distance of the end-effector to its target, same window
  double base_height = 0.0;      // m, base height change at the end
  double base_moved = 0.0;       // m, base displacement at the end
  double max_base_height = 0.0;  // m, over the whole push
  double wrench_gap = 0.0;       // N, max |F_wbc - F_measured| over the last second
};
PushResult pushOnTheEndEffector(bool external_wrench) {
  ServerSettings settings = serverSettingsFor(test::kQuadrupedUrdf);
  settings.wbc.external_wrench = external_wrench;
  SimSettings sim = test::simSettingsFor(test::kQuadrupedUrdf);
  // The end-effector of the nominal pose (where the rig starts and settles, within 1 mm).
  const RobotModel model = RobotModel::fromUrdf(sim.urdf_path, BaseType::kFloating);
  RobotData data(model);
  forwardKinematics(model, data, model.nominal_configuration);
  updateFramePlacements(model, data);
  const Eigen::Vector3d ee0 = data.frame_placement[model.frameIndex("ee")].translation;
  const double gap = 0.03, depth = 0.05;
  sim.block_enabled = true;
  sim.block.size = Eigen::Vector3d(0.3, 0.3, 0.3);
  sim.block.position_world = ee0 + Eigen::Vector3d(gap + 0.15, 0.0, 0.0);
  sim.block.contact_stiffness = 250.0;  // N/m: soft, a push of ~20 N over the 5 cm
  sim.block.contact_damping = 40.0;
  sim.block.friction = 0.2;
  LockstepRig rig(settings, sim, true);
  rig.run(0.5);
  const Eigen::Vector3d x0 = rig.eePosition();
  const Eigen::Vector3d base0 = rig.world().state().base_pose_world.translation;
  const Eigen::Vector3d target = x0 + Eigen::Vector3d(gap + depth, 0.0, 0.0);
  const double t0 = rig.now(), ramp = 1.0, seconds = 6.0;
  PushResult r;
  int samples = 0;
  rig.run(
      seconds,
      [&](double t) {
        const double s = std::min(1.0, (t - t0) / ramp);
        rig.send(x0 + s * s * (3.0 - 2.0 * s) * (target - x0), Eigen::Vector3d::Zero());
      },
      [&] {
        const Eigen::Vector3d base = rig.world().state().base_pose_world.translation;
        r.max_base_height = std::max(r.max_base_height, std::abs(base.z() - base0.z()));
        if (rig.now() < t0 + seconds - 1.0) return;
        const Eigen::Vector3d measured = rig.server().lastTick().contact_force;
        r.force += measured.norm();
        // What the WBC applies: the filtered measurement (on) or nothing (off).
        const Eigen::Vector3d applied = rig.server().wbc().externalWrench().head<3>();
        r.wrench_gap =
            std::max(r.wrench_gap,
                     ((external_wrench ? measured : Eigen::Vector3d::Zero()) - applied).norm());
        r.ee_error += (rig.eePosition() - target).norm();
        ++samples;
      });
  r.force /= samples;
  r.ee_error /= samples;
  const Eigen::Vector3d base = rig.world().state().base_pose_world.translation;
  r.base_height = base.z() - base0.z();
  r.base_moved = (base - base0).norm();
  EXPECT_EQ(rig.server().counters().dampings, 0u);
  EXPECT_EQ(rig.server().counters().qp_failures, 0u);
  return r;
}

TEST(ServerLockstep, TheMeasuredPushOnTheEndEffectorIsAKnownForceInTheWbc) {
  const PushResult on = pushOnTheEndEffector(true);
  const PushResult off = pushOnTheEndEffector(false);
  for (const auto& [name, r] : {std::pair<const char*, PushResult>{"on ", on}, {"off", off}}) {
    std::printf(
        "push 6 s, external wrench %s: force %.1f N, end-effector %.4f m from its target, base "
        "height %+.4f m (max %.4f m), base moved %.4f m; the WBC's wrench within %.2f N of the "
        "expected\n",
        name, r.force, r.ee_error, r.base_height, r.max_base_height, r.base_moved, r.wrench_gap);
  }
  // Both push (the compensated arm reaches deeper into the soft wall, so it pushes harder).
  EXPECT_GT(on.force, 15.0);
  EXPECT_GT(off.force, 10.0);
  // Measured: 4.5 mm against 2.75 cm, the base 2.85 cm against 6.9 cm (the rest is the MPC's: its
  // model has no external force, and it replans from where the push left the base).
  EXPECT_LT(on.ee_error, 0.3 * off.ee_error);
  EXPECT_LT(on.ee_error, 0.01);
  EXPECT_LT(on.base_moved, 0.6 * off.base_moved);
  EXPECT_LT(on.max_base_height, 0.01);
  EXPECT_LT(on.wrench_gap, 1.0);
  EXPECT_EQ(off.wrench_gap, 0.0);
}

}  // namespace
}  // namespace tether
