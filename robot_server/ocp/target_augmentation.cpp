#include "robot_server/ocp/target_augmentation.hpp"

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
                                             int target_dim, TargetPrediction prediction)
    : system_(std::move(system)), prediction_(prediction) {
  if (!system_) throw std::invalid_argument("ocp: TargetAugmentedSystem needs a system");
  if (target_dim <= 0) {
    throw std::invalid_argument("ocp: TargetAugmentedSystem: target_dim must be > 0 (got " +
                                std::to_string(target_dim) + ")");
  }
  layout_.base_dim = system_->stateDim();
  layout_.target_dim = target_dim;
}

void TargetAugmentedSystem::step(double t, double dt, ConstVectorRef x, ConstVectorRef u,
                                 SystemData* data, VectorRef x_next) const {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  system_->step(t, dt, x.head(n), u, data, x_next.head(n));
  x_next.segment(n, m) = x.segment(n, m);
  if (prediction_ == TargetPrediction::kConstantVelocity) x_next.segment(n, m) += dt * x.tail(m);
  x_next.tail(m) = x.tail(m);
}

void TargetAugmentedSystem::linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u,
                                      SystemData* data, VectorRef x_next, MatrixRef A,
                                      MatrixRef B) const {
  const int n = layout_.base_dim;
  const int m = layout_.target_dim;
  const int a = 2 * m;
  system_->linearize(t, dt, x.head(n), u, data, x_next.head(n), A.topLeftCorner(n, n),
                     B.topRows(n));
  x_next.segment(n, m) = x.segment(n, m);
  if (prediction_ == TargetPrediction::kConstantVelocity) x_next.segment(n, m) += dt * x.tail(m);
  x_next.tail(m) = x.tail(m);
  A.topRightCorner(n, a).setZero();
  A.bottomLeftCorner(a, n).setZero();
  auto A_aug = A.bottomRightCorner(a, a);
  A_aug.setIdentity();
  if (prediction_ == TargetPrediction::kConstantVelocity) {
    A_aug.topRightCorner(m, m).diagonal().setConstant(dt);
  }
  B.bottomRows(a).setZero();
}

}  // namespace tether
