#pragma once
// The reference y_d the MPC tracks in each controller mode (for inspection and tests). The policy
// evaluation itself, u = u_bar + K_aug (x_aug - x_bar_aug), is robot_server/wbc/policy_evaluation.

#include <Eigen/Core>

#include "robot_server/ocp/types.hpp"
#include "robot_server/teleop/controller_mode.hpp"

namespace tether {

/// The target trajectory y_d = (x_d,t0, ..., x_d,tn) the MPC is asked to track at the node times
/// times (relative t - t0): baseline x_d held; otherwise x_d + (t_i - t0) v_d, which at uniform
/// nodes t_i - t0 = (i/n) T is the paper's x_d,i = x_d + (i/n) v_d T. Returns target_dim x size.
/// Translational and constant-velocity only: with mpc.augment_acceleration the MPC's prediction
/// adds (t_i - t0)^2 / 2 a_d (TargetAugmentedSystem), which this does not.
Eigen::MatrixXd targetReference(ControllerMode mode, ConstVectorRef x_d, ConstVectorRef v_d,
                                ConstVectorRef times, double t0);

}  // namespace tether
