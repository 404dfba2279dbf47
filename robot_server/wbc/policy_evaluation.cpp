#include "robot_server/wbc/policy_evaluation.hpp"

#include <cassert>
#include <stdexcept>
#include <string>

#include "common/rotations.hpp"

namespace tether {

TargetExtras targetExtras(const Eigen::Matrix3d& rotation_ref, bool has_acceleration,
                          const Eigen::Vector3d& a_d, bool has_orientation,
                          const Eigen::Quaterniond& orientation_d, const Eigen::Vector3d& omega_d) {
  TargetExtras out;
  if (has_acceleration) out.a_d = a_d;
  if (has_orientation) {
    out.theta_d = so3Log(orientation_d.normalized().toRotationMatrix() * rotation_ref.transpose());
    out.omega_d = omega_d;
    out.orientation_engaged = 1.0;
  }
  return out;
}

TeleopPolicyEvaluator::TeleopPolicyEvaluator(ControllerMode mode, TargetAugmentation layout)
    : mode_(mode), layout_(layout), aug_indices_(layout.indices()) {
  if (layout_.target_dim != 3) {
    throw std::invalid_argument(
        "wbc: TeleopPolicyEvaluator: the target is an end-effector position (target_dim 3, got " +
        std::to_string(layout_.target_dim) + ")");
  }
}

void TeleopPolicyEvaluator::observation(ConstVectorRef x, const TargetState& target,
                                        VectorRef x_aug) const {
  const int n = layout_.base_dim;
  assert(x.size() == n && x_aug.size() == layout_.stateDim());
  const bool held = mode_ == ControllerMode::kBaseline;
  x_aug.head(n) = x;
  x_aug.segment<3>(n) = target.x_d;
  if (held) {
    x_aug.segment<3>(layout_.vdOffset()).setZero();
  } else {
    x_aug.segment<3>(layout_.vdOffset()) = target.v_d;
  }
  const TargetExtras& extras = target.extras;
  if (layout_.extensions.acceleration) {
    if (held) {
      x_aug.segment<3>(layout_.adOffset()).setZero();
    } else {
      x_aug.segment<3>(layout_.adOffset()) = extras.a_d;
    }
  }
  if (layout_.extensions.orientation) {
    x_aug.segment<3>(layout_.thetaOffset()) = extras.theta_d;
    if (held) {
      x_aug.segment<3>(layout_.omegaOffset()).setZero();
    } else {
      x_aug.segment<3>(layout_.omegaOffset()) = extras.omega_d;
    }
    if (layout_.hasOrientationEngaged()) {
      x_aug(layout_.orientationEngagedOffset()) = extras.orientation_engaged;
    }
  }
}

void TeleopPolicyEvaluator::evaluate(const FeedbackPolicy& policy, const PolicyPoint& at,
                                     ConstVectorRef x_aug, VectorRef u_out) const {
  assert(x_aug.size() == layout_.stateDim());
  switch (mode_) {
    case ControllerMode::kBaseline:
    case ControllerMode::kFeedforward:
    case ControllerMode::kOracle:
      policy.nominalInput(at, u_out);
      return;
    case ControllerMode::kAugmented:
      policy.evaluateSubset(at, aug_indices_, x_aug.tail(layout_.augmentedDim()), u_out);
      return;
    case ControllerMode::kFullFeedback:
      policy.evaluate(at, x_aug, u_out);
      return;
  }
}

}  // namespace tether
