#pragma once
// The WBC's input at t the way the server computes it: the observation packed once, the policy
// located once, then the evaluator's law.

#include "robot_server/ocp/feedback_policy.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"

namespace tether::test {

inline void policyInput(const TeleopPolicyEvaluator& evaluator, const FeedbackPolicy& policy,
                        double t, ConstVectorRef x, const TargetState& target, VectorRef u) {
  Vector x_aug(evaluator.layout().stateDim());
  evaluator.observation(x, target, x_aug);
  evaluator.evaluate(policy, policy.locate(t), x_aug, u);
}

}  // namespace tether::test
