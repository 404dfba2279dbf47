#pragma once
// The teleoperation problem whatever the robot: what the MPC and the WBC need of the arm's problem
// (arm_model.hpp) or the legged one (legged_model.hpp).

#include <memory>

#include <Eigen/Core>

#include "robot_server/ocp/problem.hpp"
#include "robot_server/ocp/target_augmentation.hpp"
#include "robot_server/teleop/kinematics_cache.hpp"

namespace tether {

/// A teleoperation problem built for one robot and mode, with what the MPC and the WBC need.
struct TeleopOcp {
  std::shared_ptr<OptimalControlProblem> problem;
  std::shared_ptr<const SharedRobotModel> model;  // the RobotSetup's model, shared by the terms
  TargetAugmentation layout;
  int ee_frame = -1;
  int q_offset = 0;  // where q = (q_b, q_j) or q_j starts in the state
  Vector x_nominal;  // the unaugmented nominal state (standing / ready pose)
  Vector u_nominal;  // gravity-compensating forces, zero joint velocities
  /// The fixed end-effector orientation (at the nominal state, F_w): the orientation cost's R_ref
  /// and, with layout.extensions.orientation, the origin of the orientation target's coordinates.
  Eigen::Matrix3d ee_rotation_ref = Eigen::Matrix3d::Identity();
  /// The cold-start input guess (nu x N): u_nominal at every node.
  Matrix coldStartInputs(int num_nodes) const;
  /// End-effector position at the unaugmented state x, from kinematics of its own (allocates: for
  /// setup, tests and reports, not the solver's or the WBC's loop).
  Eigen::Vector3d eePosition(ConstVectorRef x) const;
  /// End-effector orientation (F_w) at the unaugmented state x (likewise).
  Eigen::Matrix3d eeRotation(ConstVectorRef x) const;
  /// The augmented orientation target theta_d of an orientation R_d (F_w): Log(R_d R_ref'), the
  /// rotation vector with |theta_d| <= pi.
  Eigen::Vector3d orientationTarget(const Eigen::Matrix3d& rotation_d) const;
};

}  // namespace tether
