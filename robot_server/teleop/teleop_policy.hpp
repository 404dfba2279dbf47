#pragma once
// The whole-body controller's side of the method: the MPC observation (x, x_d, v_d) per mode (and
// the stretch blocks a_d, theta_d, omega_d when the layout has them), the
// input law per mode, u = u_bar(t) + K_aug(t) (x_aug - x_bar_aug(t)) in `augmented`, and the
// reference y_d the MPC tracks in each mode (for inspection and tests). No allocation per call.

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
};

/// The extras of an operator's sample (F_w): a_d when has_acceleration, else zero; when
/// has_orientation, theta_d = Log(R_d R_ref') of the unit quaternion orientation_d and omega_d,
/// else the fixed orientation (theta_d = 0) and zero angular velocity.
TargetExtras targetExtras(const Eigen::Matrix3d& rotation_ref, bool has_acceleration,
                          const Eigen::Vector3d& a_d, bool has_orientation,
                          const Eigen::Quaterniond& orientation_d, const Eigen::Vector3d& omega_d);

class TeleopPolicyEvaluator {
 public:
  /// Throws std::invalid_argument when layout.extensions.acceleration and target_dim != 3.
  TeleopPolicyEvaluator(ControllerMode mode, TargetAugmentation layout);

  ControllerMode mode() const { return mode_; }
  const TargetAugmentation& layout() const { return layout_; }

  /// The extras observation() and evaluate() put into the layout's extension blocks (kept until
  /// the next call; none by default).
  void setExtras(const TargetExtras& extras) { extras_ = extras; }
  const TargetExtras& extras() const { return extras_; }

  /// The MPC's initial state x' = (x, x_d, v_d[, a_d][, theta_d, omega_d]); the baseline ignores
  /// v_d, a_d and omega_d (sets them to zero: its target is held).
  void observation(ConstVectorRef x, ConstVectorRef x_d, ConstVectorRef v_d, VectorRef x_aug) const;

  /// The WBC input at time t with the measured state x and the newest target (x_d, v_d) and
  /// extras(): baseline, feedforward: u_bar(t); augmented: u_bar + K_aug (x_aug - x_bar_aug);
  /// full_feedback: u_bar + K (x' - x_bar'). (oracle: see OracleController.)
  void evaluate(const FeedbackPolicy& policy, double t, ConstVectorRef x, ConstVectorRef x_d,
                ConstVectorRef v_d, VectorRef u_out);

 private:
  ControllerMode mode_;
  TargetAugmentation layout_;
  std::vector<int> aug_indices_;
  TargetExtras extras_;
  Vector x_aug_values_;  // (x_d, v_d[, a_d][, theta_d, omega_d])
  Vector x_full_;        // (x, x_aug_values_)
};

/// The target trajectory y_d = (x_d,t0, ..., x_d,tn) the MPC is asked to track at the node times
/// times (relative t - t0): baseline x_d held; otherwise x_d + (t_i - t0) v_d, which at uniform
/// nodes t_i - t0 = (i/n) T is the paper's x_d,i = x_d + (i/n) v_d T. Returns target_dim x size.
/// Translational and constant-velocity only: with mpc.augment_acceleration the MPC's prediction
/// adds (t_i - t0)^2 / 2 a_d (TargetAugmentedSystem), which this does not.
Eigen::MatrixXd targetReference(ControllerMode mode, ConstVectorRef x_d, ConstVectorRef v_d,
                                ConstVectorRef times, double t0);

}  // namespace tether
