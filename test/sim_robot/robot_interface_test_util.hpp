#pragma once
// Commands and the drive law written out independently of protocol/robot_interface.cpp, for the
// robot interface tests.

#include <Eigen/Core>

#include "protocol/idl/tether.h"
#include "sim_robot/sim_world.hpp"

namespace tether::robot_interface_test {

inline tether_JointCommand pdCommand(const Eigen::VectorXd& tau_ff, const Eigen::VectorXd& q_ref,
                                     const Eigen::VectorXd& dq_ref, const Eigen::VectorXd& kp,
                                     const Eigen::VectorXd& kd) {
  tether_JointCommand c{};
  c.num_joints = static_cast<std::uint32_t>(q_ref.size());
  for (Eigen::Index j = 0; j < q_ref.size(); ++j) {
    c.tau_ff[j] = tau_ff(j);
    c.q_ref[j] = q_ref(j);
    c.dq_ref[j] = dq_ref(j);
    c.kp[j] = kp(j);
    c.kd[j] = kd(j);
  }
  return c;
}

/// The drive law at a simulator state, term by term as the IDL states it.
inline Eigen::VectorXd driveTorque(const tether_JointCommand& c, const SimState& s) {
  Eigen::VectorXd tau(s.joint_position.size());
  for (Eigen::Index j = 0; j < tau.size(); ++j) {
    const double position_error = c.q_ref[j] - s.joint_position(j);
    const double velocity_error = c.dq_ref[j] - s.joint_velocity(j);
    tau(j) = c.tau_ff[j] + c.kp[j] * position_error + c.kd[j] * velocity_error;
  }
  return tau;
}

/// Bitwise equality of the joint and base state of two simulator states.
inline bool sameState(const SimState& a, const SimState& b) {
  return a.step == b.step && a.joint_position == b.joint_position &&
         a.joint_velocity == b.joint_velocity && a.joint_torque == b.joint_torque &&
         a.base_pose_world.translation == b.base_pose_world.translation &&
         a.base_pose_world.rotation == b.base_pose_world.rotation &&
         a.base_linear_velocity_world == b.base_linear_velocity_world &&
         a.base_angular_velocity_world == b.base_angular_velocity_world;
}

}  // namespace tether::robot_interface_test
