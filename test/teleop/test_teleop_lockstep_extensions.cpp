// The 6-DoF stretch end to end: the robot server (lockstep, in-process simulator, the deployed
// settings) turns the operator's orientation target on the wire into the augmented orientation
// state, and the simulated arm's end-effector turns to it; with the flag off the same samples leave
// the orientation where it was. Every figure is the simulator's ground truth.

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test/server/server_test_util.hpp"

namespace tether {
namespace {

double rotationAngle(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle();
}

struct Turned {
  double orientation_error = 0.0;  // rad, end-effector against the target orientation
  double position_error = 0.0;     // m
};

Turned turnTheEndEffector(bool augment_orientation, double angle) {
  ServerSettings settings = test::serverSettingsFor(test::kArmUrdf);
  settings.teleop.arm.task.augment.orientation = augment_orientation;
  test::LockstepRig rig(settings);
  rig.run(0.5);
  const Eigen::Vector3d x = rig.eePosition();
  const Eigen::Matrix3d R0 = rig.world().linkPose("ee").rotation;
  const Eigen::Matrix3d R_d =
      Eigen::AngleAxisd(angle, Eigen::Vector3d(0.3, 1.0, -0.4).normalized()).toRotationMatrix() *
      R0;
  const Eigen::Quaterniond q_d(R_d);
  rig.run(3.0, [&](double) {
    tether_TeleopTarget t = rig.target(x, Eigen::Vector3d::Zero());
    t.has_orientation = true;
    t.orientation_d[0] = q_d.w();
    t.orientation_d[1] = q_d.x();
    t.orientation_d[2] = q_d.y();
    t.orientation_d[3] = q_d.z();
    rig.server().receiveTarget(t, rig.clock().now());
  });
  EXPECT_EQ(rig.server().mode(), ServerMode::kRunning);
  EXPECT_EQ(rig.server().counters().qp_failures, 0u);
  Turned out;
  out.orientation_error = rotationAngle(rig.world().linkPose("ee").rotation * R_d.transpose());
  out.position_error = (rig.eePosition() - x).norm();
  return out;
}

TEST(TeleopLockstepExtensions, AnOrientationTargetTurnsTheArmsEndEffector) {
  const double angle = 0.3;
  const Turned off = turnTheEndEffector(false, angle);
  const Turned on = turnTheEndEffector(true, angle);
  std::printf(
      "arm, target turned by %.2f rad: orientation error after 3 s %.4f rad with "
      "mpc.augment_orientation, %.4f rad without; position error %.4f m, %.4f m\n",
      angle, on.orientation_error, off.orientation_error, on.position_error, off.position_error);
  EXPECT_GT(off.orientation_error, 0.8 * angle);  // the paper's fixed orientation ignores it
  EXPECT_LT(on.orientation_error, 0.5 * angle);
  EXPECT_LT(on.position_error, 0.02);  // and the position still holds
}

TEST(TeleopLockstepExtensions, TheOrientationTargetBlendsInOnResumeAsThePositionDoes) {
  // The server starts on hold (no operator yet) with the fixed orientation (theta_d = 0); the
  // first target resumes it, and over resume_blend_s the orientation target turns along the
  // geodesic with the position's smoothstep s(alpha) = alpha^2 (3 - 2 alpha), not in one step.
  ServerSettings settings = test::serverSettingsFor(test::kArmUrdf);
  settings.teleop.arm.task.augment.orientation = true;
  const double blend_s = settings.safety.resume_blend_s;
  ASSERT_GT(blend_s, 0.2);
  test::LockstepRig rig(settings);
  rig.run(0.5);
  EXPECT_LT(rig.server().augmentedExtras().theta_d.norm(), 1e-12);
  const Eigen::Vector3d x = rig.eePosition();
  const double angle = 0.3;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, -0.4).normalized();
  const Eigen::Quaterniond q_d(Eigen::AngleAxisd(angle, axis).toRotationMatrix() *
                               rig.world().linkPose("ee").rotation);
  double t_first = -1.0, theta_early = -1.0, t_early = -1.0;
  rig.run(blend_s + 0.2, [&](double t) {
    tether_TeleopTarget target = rig.target(x, Eigen::Vector3d::Zero());
    target.has_orientation = true;
    target.orientation_d[0] = q_d.w();
    target.orientation_d[1] = q_d.x();
    target.orientation_d[2] = q_d.y();
    target.orientation_d[3] = q_d.z();
    rig.server().receiveTarget(target, rig.clock().now());
    if (t_first < 0) t_first = t;
    if (t_early < 0 && t - t_first >= 0.25 * blend_s) {
      t_early = t;
      theta_early = rig.server().augmentedExtras().theta_d.norm();
    }
  });
  const double theta_operator = rig.server().augmentedExtras().theta_d.norm();
  ASSERT_GT(t_early, 0.0);
  // theta_d = Log(R_d R_ref^T) of the operator's orientation: the turn relative to the fixed one.
  EXPECT_GT(theta_operator, 0.5 * angle);
  // A quarter of the way through, the smoothstep is at most s(0.25 + one tick) ~ 0.17 of the turn.
  const double alpha = std::min(1.0, (t_early - t_first + 0.01) / blend_s);
  EXPECT_LT(theta_early, alpha * alpha * (3.0 - 2.0 * alpha) * theta_operator + 1e-3);
  EXPECT_GT(theta_early, 0.0);
  std::printf(
      "orientation target on resume: |theta_d| %.4f rad at %.3f s into the %.2f s blend, "
      "%.4f rad after it\n",
      theta_early, t_early - t_first, blend_s, theta_operator);
}

TEST(TeleopLockstepExtensions, TheStatusReportsTheEndEffectorsMeasuredOrientation) {
  // What the operator's orientation coupling starts from: the end effector as measured, not the
  // identity (the arm's nominal end effector points elsewhere).
  test::LockstepRig rig(test::serverSettingsFor(test::kArmUrdf));
  rig.run(0.5);
  tether_RobotStatus status{};
  rig.server().fillStatus(status);
  const auto& q = status.ee_pose_world.orientation;
  const Eigen::Matrix3d R_status =
      Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  const Eigen::Matrix3d R_sim = rig.world().linkPose("ee").rotation;
  EXPECT_GT(rotationAngle(R_sim), 0.1);
  EXPECT_LT(rotationAngle(R_status * R_sim.transpose()), 1e-3);
}

}  // namespace
}  // namespace tether
