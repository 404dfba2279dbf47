#include "robot_server/teleop/teleop_policy.hpp"

#include <cassert>
#include <stdexcept>
#include <string>

namespace tether {

TargetExtras targetExtras(const Eigen::Matrix3d& rotation_ref, bool has_acceleration,
                          const Eigen::Vector3d& a_d, bool has_orientation,
                          const Eigen::Quaterniond& orientation_d, const Eigen::Vector3d& omega_d) {
  TargetExtras out;
  if (has_acceleration) out.a_d = a_d;
  if (has_orientation) {
    out.theta_d = so3Log(orientation_d.normalized().toRotationMatrix() * rotation_ref.transpose());
    out.omega_d = omega_d;
  }
  return out;
}

TeleopPolicyEvaluator::TeleopPolicyEvaluator(ControllerMode mode, TargetAugmentation layout)
    : mode_(mode),
      layout_(layout),
      aug_indices_(layout.indices()),
      x_aug_values_(Vector::Zero(layout.augmentedDim())),
      x_full_(Vector::Zero(layout.stateDim())) {
  if (layout_.extensions.acceleration && layout_.target_dim != 3) {
    throw std::invalid_argument(
        "teleop: TeleopPolicyEvaluator: the acceleration block needs target_dim 3 (got " +
        std::to_string(layout_.target_dim) + ")");
  }
}

void TeleopPolicyEvaluator::observation(ConstVectorRef x, ConstVectorRef x_d, ConstVectorRef v_d,
                                        VectorRef x_aug) const {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  assert(x.size() == n && x_d.size() == m && v_d.size() == m && x_aug.size() == layout_.stateDim());
  const bool held = mode_ == ControllerMode::kBaseline;
  x_aug.head(n) = x;
  x_aug.segment(n, m) = x_d;
  if (held) {
    x_aug.segment(layout_.vdOffset(), m).setZero();
  } else {
    x_aug.segment(layout_.vdOffset(), m) = v_d;
  }
  if (layout_.extensions.acceleration) {
    if (held) {
      x_aug.segment<3>(layout_.adOffset()).setZero();
    } else {
      x_aug.segment<3>(layout_.adOffset()) = extras_.a_d;
    }
  }
  if (layout_.extensions.orientation) {
    x_aug.segment<3>(layout_.thetaOffset()) = extras_.theta_d;
    if (held) {
      x_aug.segment<3>(layout_.omegaOffset()).setZero();
    } else {
      x_aug.segment<3>(layout_.omegaOffset()) = extras_.omega_d;
    }
  }
}

void TeleopPolicyEvaluator::evaluate(const FeedbackPolicy& policy, double t, ConstVectorRef x,
                                     ConstVectorRef x_d, ConstVectorRef v_d, VectorRef u_out) {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  switch (mode_) {
    case ControllerMode::kBaseline:
    case ControllerMode::kFeedforward:
    case ControllerMode::kOracle:
      policy.nominalInput(t, u_out);
      return;
    case ControllerMode::kAugmented:
      x_aug_values_.head(m) = x_d;
      x_aug_values_.segment(m, m) = v_d;
      if (layout_.extensions.acceleration) x_aug_values_.segment<3>(2 * m) = extras_.a_d;
      if (layout_.extensions.orientation) {
        x_aug_values_.segment<3>(layout_.thetaOffset() - n) = extras_.theta_d;
        x_aug_values_.segment<3>(layout_.omegaOffset() - n) = extras_.omega_d;
      }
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
