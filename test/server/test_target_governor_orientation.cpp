// The target governor on an operator's orientation: inside the configured angle from the nominal
// it passes as theta_d = Log(R_d R_ref^T); beyond it, shortened along the same geodesic and held
// (no angular velocity); an angular velocity beyond the limit is scaled to it.

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/rotations.hpp"
#include "robot_server/server/target_governor.hpp"

namespace tether {
namespace {

constexpr TimeNs kTick = 2'500'000;

struct Governed {
  TargetExtras extras;
  bool clamped = false;
};

Governed govern(const Eigen::Matrix3d& R_ref, const Eigen::Matrix3d& R_d,
                const Eigen::Vector3d& omega_d) {
  SafetySettings safety;
  safety.resume_blend_s = 0.0;  // the operator's target at once
  safety.max_orientation_angle_rad = 0.5;
  safety.max_target_angular_speed = 2.0;
  TargetGovernor governor(safety, true, R_ref);
  ReceivedTarget received;
  TargetSample& s = received.sample;
  s.seq = 1;
  s.clutch_engaged = true;
  s.x_d = Eigen::Vector3d(0.5, 0.0, 0.5);
  s.has_orientation = true;
  s.orientation_d = Eigen::Quaterniond(R_d);
  s.omega_d = omega_d;
  received.received = 10 * kTick;
  const AppliedTarget& applied =
      governor.update(&received, HoldReason::kNone, 10 * kTick, s.x_d, YawFrame{});
  EXPECT_EQ(applied.hold_reason, HoldReason::kNone);
  return {applied.state.extras, applied.clamped};
}

TEST(TargetGovernor, AnOrientationWithinTheLimitPassesAsSent) {
  const Eigen::Matrix3d R_ref = so3Exp(Eigen::Vector3d(0.0, M_PI / 2, 0.0));  // pointing down
  const Eigen::Vector3d turn(0.1, -0.2, 0.25);
  const Eigen::Vector3d omega(0.3, 0.0, -0.4);
  const Governed g = govern(R_ref, so3Exp(turn) * R_ref, omega);
  EXPECT_FALSE(g.clamped);
  EXPECT_LT((g.extras.theta_d - turn).norm(), 1e-12);
  EXPECT_LT((g.extras.omega_d - omega).norm(), 1e-15);
  EXPECT_EQ(g.extras.orientation_engaged, 1.0);
}

TEST(TargetGovernor, AnOrientationBeyondTheLimitIsShortenedAlongItsGeodesicAndHeld) {
  const Eigen::Matrix3d R_ref = so3Exp(Eigen::Vector3d(0.0, M_PI / 2, 0.0));
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, -0.4).normalized();
  const Governed g = govern(R_ref, so3Exp(1.1 * axis) * R_ref, Eigen::Vector3d(0.5, 0.0, 0.0));
  EXPECT_TRUE(g.clamped);
  EXPECT_NEAR(g.extras.theta_d.norm(), 0.5, 1e-12);
  EXPECT_LT((g.extras.theta_d.normalized() - axis).norm(), 1e-12);
  EXPECT_EQ(g.extras.omega_d.norm(), 0.0);
}

TEST(TargetGovernor, AnAngularVelocityBeyondTheLimitIsScaledToIt) {
  const Eigen::Matrix3d R_ref = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d omega(3.0, 0.0, -4.0);  // 5 rad/s
  const Governed g = govern(R_ref, so3Exp(Eigen::Vector3d(0.0, 0.0, 0.2)), omega);
  EXPECT_TRUE(g.clamped);
  EXPECT_LT((g.extras.theta_d - Eigen::Vector3d(0.0, 0.0, 0.2)).norm(), 1e-12);
  EXPECT_LT((g.extras.omega_d - 0.4 * omega).norm(), 1e-12);
}

}  // namespace
}  // namespace tether
