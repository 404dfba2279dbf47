#pragma once
// The paper's target augmentation, generic over any discrete system: x' = (x, x_d, v_d) with
// dx_d/dt = v_d and dv_d/dt = 0 (or x_d held: the baseline's constant reference). The layout says
// where the augmented block lives, so the policy evaluator can apply K_aug on it alone.

#include <memory>
#include <vector>

#include "robot_server/ocp/system.hpp"

namespace tether {

/// Where (x_d, v_d) sit in the augmented state: x_d at [x_d_offset, x_d_offset + target_dim),
/// v_d right after it.
struct TargetAugmentation {
  int base_dim = 0;    // dimension of the unaugmented state x
  int target_dim = 3;  // 3: position targets (6: position and orientation, the 6-DoF stretch)

  int xdOffset() const { return base_dim; }
  int vdOffset() const { return base_dim + target_dim; }
  int augmentedDim() const { return 2 * target_dim; }
  int stateDim() const { return base_dim + 2 * target_dim; }
  /// The indices of (x_d, v_d) in x', in order: what FeedbackPolicy::evaluateSubset takes.
  std::vector<int> indices() const;
};

/// How the target evolves over the horizon.
enum class TargetPrediction {
  kConstantVelocity,  // dx_d/dt = v_d, dv_d/dt = 0 (augmented, full_feedback, feedforward)
  kHold,              // dx_d/dt = 0 (baseline: y_d = (x_d, ..., x_d))
};

/// x'_next = (F(x, u), x_d + dt v_d, v_d) around any discrete system F. The target block is
/// integrated exactly; the wrapped system's data is passed through unchanged.
class TargetAugmentedSystem final : public DiscreteSystem {
 public:
  TargetAugmentedSystem(std::shared_ptr<const DiscreteSystem> system, int target_dim,
                        TargetPrediction prediction);

  int stateDim() const override { return layout_.stateDim(); }
  int inputDim() const override { return system_->inputDim(); }
  std::unique_ptr<SystemData> createData() const override { return system_->createData(); }
  void step(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
            VectorRef x_next) const override;
  void linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                 VectorRef x_next, MatrixRef A, MatrixRef B) const override;

  const TargetAugmentation& layout() const { return layout_; }
  TargetPrediction prediction() const { return prediction_; }
  const DiscreteSystem& unaugmented() const { return *system_; }

 private:
  std::shared_ptr<const DiscreteSystem> system_;
  TargetAugmentation layout_;
  TargetPrediction prediction_;
};

}  // namespace tether
