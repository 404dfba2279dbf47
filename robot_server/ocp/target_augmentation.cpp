#include "robot_server/ocp/target_augmentation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace tether {

std::vector<int> TargetAugmentation::indices() const {
  std::vector<int> out(static_cast<std::size_t>(augmentedDim()));
  for (int i = 0; i < augmentedDim(); ++i) out[static_cast<std::size_t>(i)] = base_dim + i;
  return out;
}

TargetAugmentedSystem::TargetAugmentedSystem(std::shared_ptr<const DiscreteSystem> system,
                                             int target_dim, TargetPrediction prediction,
                                             TargetExtensions extensions)
    : system_(std::move(system)), prediction_(prediction) {
  if (!system_) throw std::invalid_argument("ocp: TargetAugmentedSystem needs a system");
  if (!(extensions.orientation_target_weight >= 0.0)) {
    throw std::invalid_argument(
        "ocp: TargetAugmentedSystem: orientation_target_weight must be >= 0");
  }
  if (!(extensions.acceleration_decay_s >= 0.0)) {
    throw std::invalid_argument("ocp: TargetAugmentedSystem: acceleration_decay_s must be >= 0");
  }
  if (target_dim <= 0) {
    throw std::invalid_argument("ocp: TargetAugmentedSystem: target_dim must be > 0 (got " +
                                std::to_string(target_dim) + ")");
  }
  layout_.base_dim = system_->stateDim();
  layout_.target_dim = target_dim;
  layout_.extensions = extensions;
}

void TargetAugmentedSystem::stepTarget(double dt, ConstVectorRef x, VectorRef x_next) const {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  const int vo = layout_.vdOffset();
  const bool moving = prediction_ == TargetPrediction::kConstantVelocity;
  x_next.segment(n, m) = x.segment(n, m);
  if (moving) x_next.segment(n, m) += dt * x.segment(vo, m);
  x_next.segment(vo, m) = x.segment(vo, m);
  if (layout_.extensions.acceleration) {
    const int ao = layout_.adOffset();
    const AccelerationStep c = accelerationStep(dt);
    if (moving) {
      x_next.segment(n, m) += c.to_position * x.segment(ao, m);
      x_next.segment(vo, m) += c.to_velocity * x.segment(ao, m);
    }
    x_next.segment(ao, m) = (moving ? c.decay : 1.0) * x.segment(ao, m);
  }
  if (layout_.extensions.orientation) {
    const int to = layout_.thetaOffset(), wo = layout_.omegaOffset();
    const Eigen::Vector3d theta = x.segment<3>(to), omega = x.segment<3>(wo);
    if (moving) {
      x_next.segment<3>(to) = so3Log(so3Exp(dt * omega) * so3Exp(theta));
    } else {
      x_next.segment<3>(to) = theta;
    }
    x_next.segment<3>(wo) = omega;
    if (layout_.hasOrientationEngaged()) {
      x_next(layout_.orientationEngagedOffset()) = x(layout_.orientationEngagedOffset());
    }
  }
}

TargetAugmentedSystem::AccelerationStep TargetAugmentedSystem::accelerationStep(double dt) const {
  const double tau = layout_.extensions.acceleration_decay_s;
  if (!(tau > 0.0)) return {0.5 * dt * dt, dt, 1.0};
  // a(s) = a e^(-s / tau) integrated exactly over the step.
  const double decay = std::exp(-dt / tau);
  const double to_velocity = tau * (1.0 - decay);
  return {tau * (dt - to_velocity), to_velocity, decay};
}

void TargetAugmentedSystem::step(double t, double dt, ConstVectorRef x, ConstVectorRef u,
                                 SystemData* data, VectorRef x_next) const {
  const int n = layout_.base_dim;
  system_->step(t, dt, x.head(n), u, data, x_next.head(n));
  stepTarget(dt, x, x_next);
}

void TargetAugmentedSystem::linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u,
                                      SystemData* data, VectorRef x_next, MatrixRef A,
                                      MatrixRef B) const {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  const int a = layout_.augmentedDim();
  system_->linearize(t, dt, x.head(n), u, data, x_next.head(n), A.topLeftCorner(n, n),
                     B.topRows(n));
  stepTarget(dt, x, x_next);
  A.topRightCorner(n, a).setZero();
  A.bottomLeftCorner(a, n).setZero();
  auto A_aug = A.bottomRightCorner(a, a);
  A_aug.setIdentity();
  B.bottomRows(a).setZero();
  if (prediction_ != TargetPrediction::kConstantVelocity) return;
  // Rows and columns relative to the augmented block.
  A_aug.block(0, m, m, m).diagonal().setConstant(dt);
  if (layout_.extensions.acceleration) {
    const AccelerationStep c = accelerationStep(dt);
    A_aug.block(0, 2 * m, m, m).diagonal().setConstant(c.to_position);
    A_aug.block(m, 2 * m, m, m).diagonal().setConstant(c.to_velocity);
    A_aug.block(2 * m, 2 * m, m, m).diagonal().setConstant(c.decay);
  }
  if (layout_.extensions.orientation) {
    // theta' = Log(Exp(omega dt) Exp(theta)), with Exp(phi + d) = Exp(J_l(phi) d) Exp(phi) and
    // Log(Exp(e) Exp(phi)) = phi + J_l(phi)^-1 e:
    // dtheta'/dtheta = J_l(theta')^-1 Exp(omega dt) J_l(theta),
    // dtheta'/domega = J_l(theta')^-1 J_l(omega dt) dt.
    const int r = layout_.translationalDim();
    const Eigen::Vector3d theta = x.segment<3>(layout_.thetaOffset());
    const Eigen::Vector3d rot = dt * x.segment<3>(layout_.omegaOffset());
    const Eigen::Vector3d theta_next = x_next.segment<3>(layout_.thetaOffset());
    const Eigen::Matrix3d J_inv = so3LeftJacobianInverse(theta_next);
    A_aug.block<3, 3>(r, r).noalias() = J_inv * so3Exp(rot) * so3LeftJacobian(theta);
    A_aug.block<3, 3>(r, r + 3).noalias() = dt * (J_inv * so3LeftJacobian(rot));
  }
}

}  // namespace tether
