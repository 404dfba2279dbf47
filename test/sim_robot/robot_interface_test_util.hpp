#pragma once
// Commands and the drive law written out independently of protocol/robot_interface.cpp, for the
// robot interface tests.

#include <Eigen/Core>

#include "protocol/robot_samples.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether::robot_interface_test {

inline JointCommandSample pdCommand(const Eigen::VectorXd& tau_ff, const Eigen::VectorXd& q_ref,
                                    const Eigen::VectorXd& dq_ref, const Eigen::VectorXd& kp,
                                    const Eigen::VectorXd& kd) {
  JointCommandSample c;
  c.tau_ff = tau_ff;
  c.q_ref = q_ref;
  c.dq_ref = dq_ref;
  c.kp = kp;
  c.kd = kd;
  return c;
}

/// The drive law at a simulator state, term by term as the IDL states it.
inline Eigen::VectorXd driveTorque(const JointCommandSample& c, const SimState& s) {
  Eigen::VectorXd tau(s.joint_position.size());
  for (Eigen::Index j = 0; j < tau.size(); ++j) {
    const double position_error = c.q_ref(j) - s.joint_position(j);
    const double velocity_error = c.dq_ref(j) - s.joint_velocity(j);
    tau(j) = c.tau_ff(j) + c.kp(j) * position_error + c.kd(j) * velocity_error;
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
