#include "robot_server/teleop/teleop_policy.hpp"

#include <cassert>

namespace tether {

TeleopPolicyEvaluator::TeleopPolicyEvaluator(ControllerMode mode, TargetAugmentation layout)
    : mode_(mode),
      layout_(layout),
      aug_indices_(layout.indices()),
      x_aug_values_(Vector::Zero(layout.augmentedDim())),
      x_full_(Vector::Zero(layout.stateDim())) {}

void TeleopPolicyEvaluator::observation(ConstVectorRef x, ConstVectorRef x_d, ConstVectorRef v_d,
                                        VectorRef x_aug) const {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  assert(x.size() == n && x_d.size() == m && v_d.size() == m && x_aug.size() == n + 2 * m);
  x_aug.head(n) = x;
  x_aug.segment(n, m) = x_d;
  if (mode_ == ControllerMode::kBaseline) {
    x_aug.tail(m).setZero();
  } else {
    x_aug.tail(m) = v_d;
  }
}

void TeleopPolicyEvaluator::evaluate(const FeedbackPolicy& policy, double t, ConstVectorRef x,
                                     ConstVectorRef x_d, ConstVectorRef v_d, VectorRef u_out) {
  const int m = layout_.target_dim;
  switch (mode_) {
    case ControllerMode::kBaseline:
    case ControllerMode::kFeedforward:
    case ControllerMode::kOracle:
      policy.nominalInput(t, u_out);
      return;
    case ControllerMode::kAugmented:
      x_aug_values_.head(m) = x_d;
      x_aug_values_.tail(m) = v_d;
      policy.evaluateSubset(t, aug_indices_, x_aug_values_, u_out);
      return;
    case ControllerMode::kFullFeedback:
      observation(x, x_d, v_d, x_full_);
      policy.evaluate(t, x_full_, u_out);
      return;
  }
}

Eigen::MatrixXd targetReference(ControllerMode mode, ConstVectorRef x_d, ConstVectorRef v_d,
                                ConstVectorRef times, double t0) {
  Eigen::MatrixXd y_d(x_d.size(), times.size());
  for (Eigen::Index i = 0; i < times.size(); ++i) {
    y_d.col(i) = x_d;
    if (mode != ControllerMode::kBaseline) y_d.col(i) += (times(i) - t0) * v_d;
  }
  return y_d;
}

}  // namespace tether
