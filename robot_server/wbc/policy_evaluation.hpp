#pragma once
// The policy evaluation of the paper: one operator target as the MPC's augmented states hold it
// (TargetState), the MPC observation built from it, and the WBC's input law per mode,
// u = u_bar(t) + K_aug(t) (x_aug - x_bar_aug(t)) in `augmented`. No allocation per call.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "robot_server/ocp/feedback_policy.hpp"
#include "robot_server/ocp/target_augmentation.hpp"
#include "robot_server/teleop/controller_mode.hpp"

namespace tether {

/// The stretch targets beyond (x_d, v_d) (layout.extensions), in F_w like x_d. Only the blocks
/// the layout has are used; the defaults are the paper's: no acceleration, the fixed orientation.
struct TargetExtras {
  Eigen::Vector3d a_d = Eigen::Vector3d::Zero();      // target acceleration [m/s^2]
  Eigen::Vector3d theta_d = Eigen::Vector3d::Zero();  // TeleopOcp::orientationTarget(R_d)
  Eigen::Vector3d omega_d = Eigen::Vector3d::Zero();  // target angular velocity [rad/s]
  double orientation_engaged = 0.0;  // s_o: 1 while the operator sends an orientation
};

/// One operator target in F_w, as the augmented states x' = (x, x_d, v_d[, a_d][, theta_d,
/// omega_d]) hold it: what the target governor applies and the policy is evaluated with.
struct TargetState {
  TargetState() = default;
  TargetState(const Eigen::Vector3d& x_d_, const Eigen::Vector3d& v_d_,
              const TargetExtras& extras_ = {})
      : x_d(x_d_), v_d(v_d_), extras(extras_) {}

  Eigen::Vector3d x_d = Eigen::Vector3d::Zero();  // target position [m]
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();  // target velocity [m/s]
  TargetExtras extras;
};

/// The extras of an operator's sample (F_w): a_d when has_acceleration, else zero; when
/// has_orientation, theta_d = Log(R_d R_ref') of the unit quaternion orientation_d and omega_d,
/// else the fixed orientation (theta_d = 0) and zero angular velocity.
TargetExtras targetExtras(const Eigen::Matrix3d& rotation_ref, bool has_acceleration,
                          const Eigen::Vector3d& a_d, bool has_orientation,
                          const Eigen::Quaterniond& orientation_d, const Eigen::Vector3d& omega_d);

class TeleopPolicyEvaluator {
 public:
  /// Throws std::invalid_argument unless layout.target_dim is 3 (a position target).
  TeleopPolicyEvaluator(ControllerMode mode, TargetAugmentation layout);

  ControllerMode mode() const { return mode_; }
  const TargetAugmentation& layout() const { return layout_; }

  /// The MPC's initial state x' = (x, x_d, v_d[, a_d][, theta_d, omega_d]) of the target's blocks
  /// the layout has; the baseline ignores v_d, a_d and omega_d (sets them to zero: its target is
  /// held).
  void observation(ConstVectorRef x, const TargetState& target, VectorRef x_aug) const;

  /// The WBC input at the policy's point `at` with the tick's observation x_aug (observation()
  /// of the measured state and the newest target): baseline, feedforward: u_bar(t); augmented:
  /// u_bar + K_aug (x_aug - x_bar_aug) on the target's blocks; full_feedback: u_bar + K (x' -
  /// x_bar'). (oracle: see OracleController.)
  void evaluate(const FeedbackPolicy& policy, const PolicyPoint& at, ConstVectorRef x_aug,
                VectorRef u_out) const;

 private:
  ControllerMode mode_;
  TargetAugmentation layout_;
  std::vector<int> aug_indices_;  // the target's blocks in x'
};

}  // namespace tether
