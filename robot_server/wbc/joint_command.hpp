#pragma once
// The joint command to the robot: the WBC's torques with the drive's PD around the reference, or
// damping alone (no torque) when the controller cannot be trusted.

#include <Eigen/Core>

#include "protocol/robot_samples.hpp"
#include "robot_server/wbc/whole_body_controller.hpp"

namespace tether {

/// tau_ff = the WBC's torques, (q_ref, dq_ref) the reference's joints, the drive gains kp, kd,
/// into a command sized to the robot's joints. seq and stamp are the robot interface's to set.
/// Allocates nothing.
void torqueCommand(const WbcOutput& out, const WbcReference& reference, const Eigen::VectorXd& kp,
                   const Eigen::VectorXd& kd, int num_base_dofs, JointCommandSample& command);

/// No torque, damping kd about the measured joints (q_ref = 0 where q is unknown or not finite).
/// Allocates nothing.
void dampingCommand(const Eigen::VectorXd& q, bool q_known, const Eigen::VectorXd& kd,
                    int num_base_dofs, JointCommandSample& command);

}  // namespace tether
