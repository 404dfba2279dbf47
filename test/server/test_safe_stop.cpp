// The safe stop: on an e-stop the quadruped keeps standing, then lowers itself gently to
// rest on its feet and stands up again on release; the arm holds its end-effector. Lockstep,
// the simulator's ground truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test/server/server_test_util.hpp"

namespace tether {
namespace {

using test::LockstepRig;
using test::serverSettingsFor;

constexpr double kFootRadius =
    0.02;  // the feet's spheres (deploy/robots/quadruped_manipulator.urdf)

struct FootPose {
  Eigen::Vector3d position;  // of the sphere's centre
  Eigen::Matrix3d rotation;
};

std::vector<FootPose> footPoses(const SimWorld& world) {
  std::vector<FootPose> out;
  for (const std::string& foot : world.settings().foot_links) {
    const Transform pose = world.linkPose(foot);
    out.push_back({pose.translation, pose.rotation});
  }
  return out;
}

/// How far the feet slipped on the ground: each sphere's displacement less its rolling (a ball
/// that rolls by the rotation vector phi without slipping moves its centre by r phi x z: folding
/// the legs rolls the feet by up to 8 mm).
double maxSlip(const std::vector<FootPose>& feet, const std::vector<FootPose>& feet0) {
  double slip = 0.0;
  for (std::size_t k = 0; k < feet.size(); ++k) {
    const Eigen::AngleAxisd turn(feet[k].rotation * feet0[k].rotation.transpose());
    const Eigen::Vector3d rolled =
        kFootRadius * (turn.angle() * turn.axis()).cross(Eigen::Vector3d::UnitZ());
    slip = std::max(slip, (feet[k].position - feet0[k].position - rolled).norm());
  }
  return slip;
}

std::string statusMessage(TeleopServer& server) {
  tether_RobotStatus status{};
  server.fillStatus(status);
  return status.message;
}

/// What a stretch of the run saw of the base (ground truth, every WBC tick).
struct BaseTrace {
  double min_z = 1e9, max_z = -1e9;
  double peak_vz = 0.0;  // m/s, |vertical velocity|
  double max_slip = 0.0;
  bool left_safe_stop = false;
};

BaseTrace runStopped(LockstepRig& rig, double seconds, const std::vector<FootPose>& feet0,
                     bool expect_safe_stop = true) {
  BaseTrace trace;
  rig.run(seconds, {}, [&] {
    const SimState& s = rig.world().state();
    trace.min_z = std::min(trace.min_z, s.base_pose_world.translation.z());
    trace.max_z = std::max(trace.max_z, s.base_pose_world.translation.z());
    trace.peak_vz = std::max(trace.peak_vz, std::abs(s.base_linear_velocity_world.z()));
    trace.max_slip = std::max(trace.max_slip, maxSlip(footPoses(rig.world()), feet0));
    if (expect_safe_stop && rig.server().mode() != ServerMode::kSafeStop) {
      trace.left_safe_stop = true;
    }
  });
  return trace;
}

TEST(SafeStop, QuadrupedStandsFiveSecondsThenLowersGentlyToRestAndStandsUpOnRelease) {
  const ServerSettings settings = serverSettingsFor(test::kQuadrupedUrdf);
  const SafetySettings& safety = settings.safety;
  ASSERT_EQ(safety.stop, StopBehaviour::kSafe);  // deploy/robot.yaml's default
  LockstepRig rig(settings);
  rig.run(1.0);  // standing, the MPC's policy followed
  const std::vector<FootPose> feet0 = footPoses(rig.world());
  double feet_z = 0.0;
  for (const FootPose& p : feet0) feet_z += p.position.z() / static_cast<double>(feet0.size());
  const double z_stand = rig.world().state().base_pose_world.translation.z();
  const double z_rest = feet_z + safety.rest_height_fraction * (z_stand - feet_z);
  const double lowering_s = 1.875 * (z_stand - z_rest) / safety.rest_speed;  // minimum jerk

  rig.server().setEstop(true);
  const BaseTrace hold = runStopped(rig, safety.lower_after_s, feet0);
  const std::string holding = statusMessage(rig.server());
  const BaseTrace lower = runStopped(rig, lowering_s + 1.5, feet0);
  const std::string rested = statusMessage(rig.server());
  const double z_at_rest = rig.world().state().base_pose_world.translation.z();
  const Eigen::Vector3d ee_at_rest = rig.eePosition();
  tether_RobotStatus status{};
  rig.server().fillStatus(status);

  rig.server().setEstop(false);
  const BaseTrace up = runStopped(rig, lowering_s, feet0);
  const std::string standing = statusMessage(rig.server());
  const BaseTrace after = runStopped(rig, 2.0, feet0, false);
  const double z_final = rig.world().state().base_pose_world.translation.z();
  const ServerCounters c = rig.server().counters();

  std::printf(
      "safe stop: standing %.4f m; held %.1f s: min %.4f m (%.1f %%), foot slip %.5f m; lowered "
      "over %.1f s: peak |v_z| %.4f m/s (bound %.3f), rest %.4f m (configured %.4f), foot slip "
      "%.4f m, ee at %.4f m; stood up: peak |v_z| %.4f m/s, %.4f m (%.1f %%), foot slip %.4f m\n",
      z_stand, safety.lower_after_s, hold.min_z, 100.0 * hold.min_z / z_stand, hold.max_slip,
      lowering_s, lower.peak_vz, safety.rest_speed, z_at_rest, z_rest, lower.max_slip,
      ee_at_rest.z(), up.peak_vz, z_final, 100.0 * z_final / z_stand,
      std::max(up.max_slip, after.max_slip));
  std::printf("  status: '%s' -> '%s' -> '%s'\n", holding.c_str(), rested.c_str(),
              standing.c_str());

  // Held: above 90 % of the standing height (in fact within a few mm) for lower_after_s.
  EXPECT_GT(hold.min_z, 0.9 * z_stand);
  EXPECT_LT(z_stand - hold.min_z, 0.01);
  EXPECT_LT(hold.max_slip, 0.003);
  EXPECT_FALSE(hold.left_safe_stop);
  EXPECT_EQ(holding, "e-stop: holding stance");
  // Lowered gently: the speed bound (with a little tracking lag), to the configured rest height,
  // the feet where they were.
  EXPECT_LT(lower.peak_vz, 1.25 * safety.rest_speed);
  EXPECT_GT(lower.peak_vz, 0.7 * safety.rest_speed);  // it did move at about that speed
  EXPECT_NEAR(z_at_rest, z_rest, 0.005);
  EXPECT_LT(lower.max_slip, 0.004);
  EXPECT_FALSE(lower.left_safe_stop);
  EXPECT_EQ(rested, "e-stop: lowered to rest");
  EXPECT_EQ(status.mode, tether_ROBOT_MODE_HOLD);  // controlled: not the FAULT of damping
  // Released: stands back up the same way, then holds (no operator) at its standing height.
  EXPECT_LT(up.peak_vz, 1.25 * safety.rest_speed);
  EXPECT_FALSE(up.left_safe_stop);
  EXPECT_EQ(standing, "e-stop released: standing up");
  EXPECT_NEAR(z_final, z_stand, 0.02 * z_stand);
  EXPECT_LT(after.max_slip, 0.004);
  EXPECT_EQ(rig.server().mode(), ServerMode::kHold);
  EXPECT_EQ(c.dampings, 0u);
  EXPECT_EQ(c.qp_failures, 0u);
  EXPECT_EQ(c.safe_stops, 1u);
}

TEST(SafeStop, ArmHoldsItsEndEffectorWhileTheOperatorMovesOnAndFollowsAfterRelease) {
  LockstepRig rig(serverSettingsFor(test::kArmUrdf));
  rig.run(0.5);
  const Eigen::Vector3d x0 = rig.eePosition();
  const Eigen::Vector3d x1 = x0 + Eigen::Vector3d(0.0, 0.05, -0.05);
  rig.run(2.0, [&](double) { rig.send(x1, Eigen::Vector3d::Zero()); });
  ASSERT_EQ(rig.server().mode(), ServerMode::kRunning);
  // Stopped while the operator goes on to a target 10 cm further: the arm stays put.
  const Eigen::Vector3d x2 = x1 + Eigen::Vector3d(0.0, 0.1, 0.0);
  rig.server().setEstop(true);
  const Eigen::Vector3d held = rig.eePosition();
  double max_move = 0.0;
  bool left_safe_stop = false;
  rig.run(
      7.0, [&](double) { rig.send(x2, Eigen::Vector3d::Zero()); },
      [&] {
        max_move = std::max(max_move, (rig.eePosition() - held).norm());
        left_safe_stop = left_safe_stop || rig.server().mode() != ServerMode::kSafeStop;
      });
  const std::string message = statusMessage(rig.server());
  rig.server().setEstop(false);
  rig.run(2.5, [&](double) { rig.send(x2, Eigen::Vector3d::Zero()); });
  const double error = (rig.eePosition() - x2).norm();
  std::printf(
      "arm e-stop: end-effector moved %.4f m in 7 s stopped ('%s'); %.4f m from the "
      "operator's target 2.5 s after release\n",
      max_move, message.c_str(), error);
  EXPECT_LT(max_move, 0.003);
  EXPECT_FALSE(left_safe_stop);
  EXPECT_EQ(message, "e-stop: holding posture");
  EXPECT_EQ(rig.server().mode(), ServerMode::kRunning);
  EXPECT_LT(error, 0.01);
  EXPECT_EQ(rig.server().counters().dampings, 0u);
}

TEST(SafeStop, AFaultDuringTheStopStillDampsAndTheStopResumesFromWhereTheRobotIs) {
  LockstepRig rig(serverSettingsFor(test::kQuadrupedUrdf));
  rig.run(0.5);
  rig.server().setEstop(true);
  rig.run(0.5);
  ASSERT_EQ(rig.server().mode(), ServerMode::kSafeStop);
  rig.interface().setCorrupt(true);  // a non-finite state: the controller cannot be trusted
  rig.run(0.02);
  EXPECT_EQ(rig.server().mode(), ServerMode::kDamping);
  EXPECT_EQ(rig.interface().lastCommand().kp[0], 0.0);
  rig.interface().setCorrupt(false);
  rig.server().clearFault();
  rig.run(0.5);
  EXPECT_EQ(rig.server().mode(), ServerMode::kSafeStop);  // the e-stop is still engaged
  EXPECT_EQ(rig.server().counters().dampings, 1u);
  EXPECT_EQ(rig.server().counters().safe_stops, 2u);
}

}  // namespace
}  // namespace tether
