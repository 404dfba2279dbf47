#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/rotations.hpp"
#include "common/se3.hpp"

namespace tether {
namespace {

Eigen::Vector3d randomEuler(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-M_PI + 1e-3, M_PI - 1e-3);
  std::uniform_real_distribution<double> pitch(-M_PI / 2 + 0.05, M_PI / 2 - 0.05);
  return {angle(rng), pitch(rng), angle(rng)};
}

TEST(Rotations, EulerZyxMatchesAxisAngleComposition) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d e = randomEuler(rng);
    const Eigen::Matrix3d expected = (Eigen::AngleAxisd(e(0), Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(e(1), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(e(2), Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
    const Eigen::Matrix3d R = eulerZyxToRotation<double>(e);
    EXPECT_LT((R - expected).norm(), 1e-14);
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(Rotations, RoundTripsThroughMatrixAndQuaternion) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d e = randomEuler(rng);
    EXPECT_LT((rotationToEulerZyx<double>(eulerZyxToRotation<double>(e)) - e).norm(), 1e-12);
    EXPECT_LT((quaternionToEulerZyx(eulerZyxToQuaternion(e)) - e).norm(), 1e-12);
    const Eigen::Quaterniond q = eulerZyxToQuaternion(e);
    EXPECT_LT((q.toRotationMatrix() - eulerZyxToRotation<double>(e)).norm(), 1e-14);
  }
}

TEST(Rotations, EulerRateMapMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const double h = 1e-6;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d e = randomEuler(rng);
    const Eigen::Vector3d e_dot(normal(rng), normal(rng), normal(rng));
    // skew(omega_world) = dR/dt R^T with dR/dt by central differences along e_dot.
    const Eigen::Matrix3d R_dot =
        (eulerZyxToRotation<double>(e + h * e_dot) - eulerZyxToRotation<double>(e - h * e_dot)) /
        (2 * h);
    const Eigen::Matrix3d Omega = R_dot * eulerZyxToRotation<double>(e).transpose();
    const Eigen::Vector3d omega_fd(Omega(2, 1), Omega(0, 2), Omega(1, 0));
    const Eigen::Vector3d omega_world = eulerZyxRatesToAngularVelocityWorld<double>(e) * e_dot;
    EXPECT_LT((omega_world - omega_fd).norm(), 1e-8 * (1 + omega_fd.norm()));
    EXPECT_LT((Omega + Omega.transpose()).norm(), 1e-8);  // skew-symmetric as it must be
    // Body frame: omega_body = R^T omega_world.
    const Eigen::Vector3d omega_body = eulerZyxRatesToAngularVelocityBody<double>(e) * e_dot;
    EXPECT_LT((omega_body - eulerZyxToRotation<double>(e).transpose() * omega_fd).norm(),
              1e-8 * (1 + omega_fd.norm()));
    // The inverse map recovers the rates.
    EXPECT_LT((angularVelocityWorldToEulerZyxRates<double>(e) * omega_world - e_dot).norm(),
              1e-10 * (1 + e_dot.norm()));
  }
}

TEST(Rotations, SkewIsTheCrossProduct) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0), b(-0.7, 0.1, 0.4);
  EXPECT_LT((skew<double>(a) * b - a.cross(b)).norm(), 1e-15);
}

TEST(Rotations, WrapAngle) {
  EXPECT_NEAR(wrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-15);
  EXPECT_NEAR(wrapAngle(-3 * M_PI / 2), M_PI / 2, 1e-15);
  EXPECT_NEAR(wrapAngle(M_PI), M_PI, 1e-15);
  EXPECT_NEAR(wrapAngle(-M_PI), M_PI, 1e-15);
  EXPECT_NEAR(wrapAngle(0.25 + 4 * M_PI), 0.25, 1e-14);
}

TEST(Transform, ComposesAndInverts) {
  std::mt19937 rng(4);
  Transform T_ab, T_bc;
  T_ab.rotation = eulerZyxToRotation<double>(randomEuler(rng));
  T_ab.translation = {0.3, -0.2, 1.0};
  T_bc.rotation = eulerZyxToRotation<double>(randomEuler(rng));
  T_bc.translation = {-1.0, 0.5, 0.25};
  const Eigen::Vector3d p_c(0.1, 0.2, 0.3);
  const Eigen::Vector3d p_a = T_ab.transformPoint(T_bc.transformPoint(p_c));
  EXPECT_LT(((T_ab * T_bc).transformPoint(p_c) - p_a).norm(), 1e-14);
  EXPECT_LT(((T_ab * T_bc).inverse().transformPoint(p_a) - p_c).norm(), 1e-14);
  EXPECT_LT(((T_ab * T_ab.inverse()).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-14);
  EXPECT_LT(((T_ab * T_bc).matrix() - T_ab.matrix() * T_bc.matrix()).norm(), 1e-14);
}

TEST(Transform, YawFrameKeepsHeadingAndProjectsToGround) {
  Transform base;
  base.rotation = eulerZyxToRotation<double>(Eigen::Vector3d(0.7, 0.2, -0.1));
  base.translation = {1.0, 2.0, 0.5};
  const Transform F_r = yawFrame(base, 0.05);
  EXPECT_LT((F_r.translation - Eigen::Vector3d(1.0, 2.0, 0.05)).norm(), 1e-15);
  const Eigen::Vector3d e = rotationToEulerZyx<double>(F_r.rotation);
  EXPECT_NEAR(e(0), 0.7, 1e-14);
  EXPECT_NEAR(e(1), 0.0, 1e-14);
  EXPECT_NEAR(e(2), 0.0, 1e-14);
  EXPECT_LT((F_r.rotation.col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);  // z up
  // The frame's x axis is the base x axis projected onto the ground plane, normalized.
  Eigen::Vector3d heading = base.rotation.col(0);
  heading.z() = 0;
  EXPECT_LT((F_r.rotation.col(0) - heading.normalized()).norm(), 1e-14);
}

}  // namespace
}  // namespace tether
