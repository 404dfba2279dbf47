#pragma once
// The paper's target augmentation, generic over any discrete system: x' = (x, x_d, v_d) with
// dx_d/dt = v_d and dv_d/dt = 0 (or x_d held: the baseline's constant reference). The layout says
// where the augmented block lives, so the policy evaluator can apply K_aug on it alone.
//
// The paper's discussion proposes two extensions, each behind a flag (off: the layout, the
// dynamics and everything downstream are exactly the paper's):
// - acceleration: x' = (x, x_d, v_d, a_d), dv_d/dt = a_d, da_d/dt = 0, or with a decay time tau
//   da_d/dt = -a_d / tau (an operator's acceleration is brief: held over a 1 s horizon it would
//   carry the predicted target metres away);
// - orientation: (theta_d, omega_d) appended, the orientation target R_d = Exp(theta_d) R_ref as a
//   rotation vector relative to a fixed orientation R_ref (the task's nominal one) and omega_d its
//   angular velocity in the world frame, dR_d/dt = [omega_d]x R_d, domega_d/dt = 0; with an
//   orientation target weight, one more entry s_o after omega_d: 1 while the operator sends an
//   orientation, 0 while it sends none, constant over the horizon (a parameter the orientation
//   cost's weight depends on: a position-only operator keeps the fixed orientation's weight).
// Why a rotation vector about R_ref and not ZYX Euler angles: a gripper pointing down is at the
// Euler chart's pitch singularity, where T(theta) is singular; the rotation vector is singular
// only at |theta_d| = 2 pi (its chart jumps at pi, far from any operator's wrist motion), is
// exactly linear in omega_d to first order around R_ref (J_l(0) = I), and integrates a constant
// omega_d exactly: theta_d' = Log(Exp(omega_d dt) Exp(theta_d)).

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "common/rotations.hpp"  // so3Exp, so3Log: the orientation block's chart
#include "robot_server/ocp/system.hpp"

namespace tether {

/// The optional blocks after (x_d, v_d).
struct TargetExtensions {
  bool acceleration = false;  // a_d (target_dim) after v_d
  bool orientation = false;   // (theta_d, omega_d) in R^6 after the translational blocks
  /// tau of da_d/dt = -a_d / tau over the horizon (0: a_d held constant).
  double acceleration_decay_s = 0.0;
  /// > 0: the orientation block ends with s_o, and the orientation cost weighs the operator's
  /// R_d with this weight while s_o = 1 (the task's own weight while s_o = 0).
  double orientation_target_weight = 0.0;

  bool any() const { return acceleration || orientation; }
};

/// Where (x_d, v_d[, a_d][, theta_d, omega_d]) sit in the augmented state: x_d at
/// [xdOffset, xdOffset + target_dim), then v_d, then a_d, theta_d, omega_d when enabled.
struct TargetAugmentation {
  int base_dim = 0;    // dimension of the unaugmented state x
  int target_dim = 3;  // 3: end-effector position targets
  TargetExtensions extensions{};

  int xdOffset() const { return base_dim; }
  int vdOffset() const { return base_dim + target_dim; }
  /// Valid when extensions.acceleration.
  int adOffset() const { return base_dim + 2 * target_dim; }
  /// Valid when extensions.orientation.
  int thetaOffset() const { return base_dim + translationalDim(); }
  int omegaOffset() const { return thetaOffset() + 3; }
  /// Valid when hasOrientationEngaged(): s_o.
  int orientationEngagedOffset() const { return omegaOffset() + 3; }
  bool hasOrientationEngaged() const {
    return extensions.orientation && extensions.orientation_target_weight > 0.0;
  }
  /// (x_d, v_d[, a_d]).
  int translationalDim() const { return (extensions.acceleration ? 3 : 2) * target_dim; }
  int augmentedDim() const {
    return translationalDim() + (extensions.orientation ? 6 : 0) +
           (hasOrientationEngaged() ? 1 : 0);
  }
  int stateDim() const { return base_dim + augmentedDim(); }
  /// The indices of the augmented block in x', in order: what FeedbackPolicy::evaluateSubset
  /// takes.
  std::vector<int> indices() const;
};

/// How the target evolves over the horizon.
enum class TargetPrediction {
  kConstantVelocity,  // dx_d/dt = v_d, dv_d/dt = 0 (or a_d), dR_d/dt = [omega_d]x R_d
  kHold,              // every target block held (baseline: y_d = (x_d, ..., x_d))
};

/// x'_next = (F(x, u), x_d + dt v_d [+ dt^2/2 a_d], v_d [+ dt a_d], [a_d],
/// [Log(Exp(omega_d dt) Exp(theta_d)), omega_d]) around any discrete system F. The target blocks
/// are integrated exactly; the wrapped system's data is passed through unchanged.
class TargetAugmentedSystem final : public DiscreteSystem {
 public:
  TargetAugmentedSystem(std::shared_ptr<const DiscreteSystem> system, int target_dim,
                        TargetPrediction prediction, TargetExtensions extensions = {});

  int stateDim() const override { return layout_.stateDim(); }
  int inputDim() const override { return system_->inputDim(); }
  std::unique_ptr<SystemData> createData(SharedData* shared = nullptr) const override {
    return system_->createData(shared);
  }
  void step(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
            VectorRef x_next) const override;
  void linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                 VectorRef x_next, MatrixRef A, MatrixRef B) const override;

  const TargetAugmentation& layout() const { return layout_; }
  TargetPrediction prediction() const { return prediction_; }
  const DiscreteSystem& unaugmented() const { return *system_; }

 private:
  void stepTarget(double dt, ConstVectorRef x, VectorRef x_next) const;
  /// Over one step, what a_d adds to x_d and v_d and what is left of it.
  struct AccelerationStep {
    double to_position, to_velocity, decay;
  };
  AccelerationStep accelerationStep(double dt) const;

  std::shared_ptr<const DiscreteSystem> system_;
  TargetAugmentation layout_;
  TargetPrediction prediction_;
};

}  // namespace tether
