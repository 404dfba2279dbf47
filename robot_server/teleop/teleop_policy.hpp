#pragma once
// The whole-body controller's side of the method: the MPC observation (x, x_d, v_d) per mode, the
// input law per mode, u = u_bar(t) + K_aug(t) (x_aug - x_bar_aug(t)) in `augmented`, and the
// reference y_d the MPC tracks in each mode (for inspection and tests). No allocation per call.

#include <vector>

#include <Eigen/Core>

#include "robot_server/ocp/feedback_policy.hpp"
#include "robot_server/ocp/target_augmentation.hpp"
#include "robot_server/teleop/controller_mode.hpp"

namespace tether {

class TeleopPolicyEvaluator {
 public:
  TeleopPolicyEvaluator(ControllerMode mode, TargetAugmentation layout);

  ControllerMode mode() const { return mode_; }
  const TargetAugmentation& layout() const { return layout_; }

  /// The MPC's initial state x' = (x, x_d, v_d); the baseline ignores v_d (sets it to zero).
  void observation(ConstVectorRef x, ConstVectorRef x_d, ConstVectorRef v_d, VectorRef x_aug) const;

  /// The WBC input at time t with the measured state x and the newest target (x_d, v_d):
  /// baseline, feedforward: u_bar(t); augmented: u_bar + K_aug (x_aug - x_bar_aug);
  /// full_feedback: u_bar + K (x' - x_bar'). (oracle: see OracleController.)
  void evaluate(const FeedbackPolicy& policy, double t, ConstVectorRef x, ConstVectorRef x_d,
                ConstVectorRef v_d, VectorRef u_out);

 private:
  ControllerMode mode_;
  TargetAugmentation layout_;
  std::vector<int> aug_indices_;
  Vector x_aug_values_;  // (x_d, v_d)
  Vector x_full_;        // (x, x_d, v_d)
};

/// The target trajectory y_d = (x_d,t0, ..., x_d,tn) the MPC is asked to track at the node times
/// times (relative t - t0): baseline x_d held; otherwise x_d + (t_i - t0) v_d, which at uniform
/// nodes t_i - t0 = (i/n) T is the paper's x_d,i = x_d + (i/n) v_d T. Returns target_dim x size.
Eigen::MatrixXd targetReference(ControllerMode mode, ConstVectorRef x_d, ConstVectorRef v_d,
                                ConstVectorRef times, double t0);

}  // namespace tether
