// The robot interface's conventions (protocol/robot_interface.hpp): the drive law of a
// JointCommand.

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "protocol/robot_interface.hpp"

namespace tether {
namespace {

TEST(CommandTorque, IsFeedForwardPlusPdByHand) {
  JointCommandSample c;
  c.setJoints(3);
  const double tau_ff[3] = {1.0, -2.0, 0.5};
  const double kp[3] = {100.0, 50.0, 0.0};
  const double kd[3] = {2.0, 1.0, 3.0};
  const double q_ref[3] = {0.1, -0.2, 0.3};
  const double dq_ref[3] = {0.0, 0.5, -1.0};
  for (int j = 0; j < 3; ++j) {
    c.tau_ff(j) = tau_ff[j];
    c.kp(j) = kp[j];
    c.kd(j) = kd[j];
    c.q_ref(j) = q_ref[j];
    c.dq_ref(j) = dq_ref[j];
  }
  const Eigen::Vector3d q(0.05, -0.1, 0.3);
  const Eigen::Vector3d dq(0.2, 0.5, 1.0);
  // Into the head of a longer vector: the entries past n stay as they were.
  Eigen::VectorXd tau = Eigen::VectorXd::Constant(5, 42.0);
  commandTorque(c, q, dq, tau.head(3));
  // 1 + 100 (0.1 - 0.05) + 2 (0 - 0.2); -2 + 50 (-0.2 + 0.1) + 1 (0.5 - 0.5); 0.5 + 0 + 3 (-1 - 1)
  EXPECT_NEAR(tau(0), 5.6, 1e-12);
  EXPECT_NEAR(tau(1), -7.0, 1e-12);
  EXPECT_NEAR(tau(2), -5.5, 1e-12);
  EXPECT_EQ(tau(3), 42.0);
  EXPECT_EQ(tau(4), 42.0);
}

}  // namespace
}  // namespace tether
