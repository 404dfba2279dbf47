#pragma once
// The dynamics of an optimal control problem: a continuous flow map dx/dt = f(x, u, t) with its
// linearization, or a discrete map x_next = F(x, u, t, dt). DiscretizedSystem turns the first into
// the second with explicit Euler or RK4, Jacobians included.

#include <memory>

#include "robot_server/ocp/term_data.hpp"
#include "robot_server/ocp/types.hpp"

namespace tether {

/// Scratch space of a system, one per solver worker (Model/Data split). A system that needs one
/// derives from it, returns it from createData() and static_casts the pointer it gets back in
/// flow/step calls.
struct SystemData {
  virtual ~SystemData() = default;
};

/// dx/dt = f(x, u, t) and its Jacobians. Implementations are immutable (const, thread-safe).
class ContinuousSystem {
 public:
  virtual ~ContinuousSystem() = default;
  virtual int stateDim() const = 0;
  virtual int inputDim() const = 0;
  /// shared: the worker's shared data (null: the system makes what it needs).
  virtual std::unique_ptr<SystemData> createData(SharedData* shared = nullptr) const {
    (void)shared;
    return nullptr;
  }

  /// dxdt = f(x, u, t).
  virtual void flow(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                    VectorRef dxdt) const = 0;
  /// dxdt = f(x, u, t), A = df/dx, B = df/du.
  virtual void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                         VectorRef dxdt, MatrixRef A, MatrixRef B) const = 0;
};

/// x_next = F(x, u, t, dt) and its Jacobians; what the solver works with.
class DiscreteSystem {
 public:
  virtual ~DiscreteSystem() = default;
  virtual int stateDim() const = 0;
  virtual int inputDim() const = 0;
  /// shared: the worker's shared data (null: the system makes what it needs).
  virtual std::unique_ptr<SystemData> createData(SharedData* shared = nullptr) const {
    (void)shared;
    return nullptr;
  }

  virtual void step(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                    VectorRef x_next) const = 0;
  /// x_next = F(x, u, t, dt), A = dF/dx, B = dF/du.
  virtual void linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                         VectorRef x_next, MatrixRef A, MatrixRef B) const = 0;
};

enum class Integrator { kExplicitEuler, kRk4 };

/// A continuous system integrated over one step of length dt with a zero-order hold on u.
class DiscretizedSystem final : public DiscreteSystem {
 public:
  DiscretizedSystem(std::shared_ptr<const ContinuousSystem> continuous, Integrator integrator);

  int stateDim() const override { return continuous_->stateDim(); }
  int inputDim() const override { return continuous_->inputDim(); }
  std::unique_ptr<SystemData> createData(SharedData* shared = nullptr) const override;
  void step(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
            VectorRef x_next) const override;
  void linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                 VectorRef x_next, MatrixRef A, MatrixRef B) const override;

  Integrator integrator() const { return integrator_; }
  const ContinuousSystem& continuous() const { return *continuous_; }

 private:
  std::shared_ptr<const ContinuousSystem> continuous_;
  Integrator integrator_;
};

}  // namespace tether
