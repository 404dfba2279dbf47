#include "robot_server/ocp/system.hpp"

#include <stdexcept>
#include <utility>

namespace tether {
namespace {

/// Stage derivatives of one integration step, sized at creation (one per solver worker).
struct DiscretizationData final : SystemData {
  DiscretizationData(int nx, int nu, std::unique_ptr<SystemData> continuous_data)
      : inner(std::move(continuous_data)),
        x_stage(nx),
        k(nx),
        k_sum(nx),
        A_stage(nx, nx),
        B_stage(nx, nu),
        Jx{Matrix(nx, nx), Matrix(nx, nx)},
        Ju{Matrix(nx, nu), Matrix(nx, nu)} {}

  std::unique_ptr<SystemData> inner;
  Vector x_stage;  // argument of the current RK stage
  Vector k;        // current stage slope
  Vector k_sum;    // k1 + 2 k2 + 2 k3 + k4
  Matrix A_stage;  // df/dx at the stage argument
  Matrix B_stage;  // df/du at the stage argument
  Matrix Jx[2];    // d k_i / dx of the previous and current stage
  Matrix Ju[2];    // d k_i / du of the previous and current stage
};

}  // namespace

DiscretizedSystem::DiscretizedSystem(std::shared_ptr<const ContinuousSystem> continuous,
                                     Integrator integrator)
    : continuous_(std::move(continuous)), integrator_(integrator) {
  if (!continuous_) throw std::invalid_argument("ocp: DiscretizedSystem needs a continuous system");
}

std::unique_ptr<SystemData> DiscretizedSystem::createData(SharedData* shared) const {
  return std::make_unique<DiscretizationData>(stateDim(), inputDim(),
                                              continuous_->createData(shared));
}

void DiscretizedSystem::step(double t, double dt, ConstVectorRef x, ConstVectorRef u,
                             SystemData* data, VectorRef x_next) const {
  auto& d = *static_cast<DiscretizationData*>(data);
  if (integrator_ == Integrator::kExplicitEuler) {
    continuous_->flow(t, x, u, d.inner.get(), d.k);
    x_next = x + dt * d.k;
    return;
  }
  // RK4: k1 = f(x), k2 = f(x + dt/2 k1), k3 = f(x + dt/2 k2), k4 = f(x + dt k3).
  const double half = 0.5 * dt;
  continuous_->flow(t, x, u, d.inner.get(), d.k);
  d.k_sum = d.k;
  d.x_stage = x + half * d.k;
  continuous_->flow(t + half, d.x_stage, u, d.inner.get(), d.k);
  d.k_sum += 2.0 * d.k;
  d.x_stage = x + half * d.k;
  continuous_->flow(t + half, d.x_stage, u, d.inner.get(), d.k);
  d.k_sum += 2.0 * d.k;
  d.x_stage = x + dt * d.k;
  continuous_->flow(t + dt, d.x_stage, u, d.inner.get(), d.k);
  d.k_sum += d.k;
  x_next = x + (dt / 6.0) * d.k_sum;
}

void DiscretizedSystem::linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u,
                                  SystemData* data, VectorRef x_next, MatrixRef A,
                                  MatrixRef B) const {
  auto& d = *static_cast<DiscretizationData*>(data);
  if (integrator_ == Integrator::kExplicitEuler) {
    continuous_->linearize(t, x, u, d.inner.get(), d.k, d.A_stage, d.B_stage);
    x_next = x + dt * d.k;
    A = dt * d.A_stage;
    A.diagonal().array() += 1.0;
    B = dt * d.B_stage;
    return;
  }
  // Chain rule through the stages: with x_i = x + c_i dt k_{i-1},
  // dk_i/dx = A_i (I + c_i dt dk_{i-1}/dx) and dk_i/du = A_i c_i dt dk_{i-1}/du + B_i.
  const double half = 0.5 * dt;
  const double stage_offset[4] = {0.0, half, half, dt};
  const double stage_weight[4] = {1.0, 2.0, 2.0, 1.0};
  A.setIdentity();
  B.setZero();
  d.x_stage = x;
  int current = 0;
  for (int i = 0; i < 4; ++i) {
    continuous_->linearize(t + stage_offset[i], d.x_stage, u, d.inner.get(), d.k, d.A_stage,
                           d.B_stage);
    Matrix& Jx = d.Jx[current];
    Matrix& Ju = d.Ju[current];
    if (i == 0) {
      Jx = d.A_stage;
      Ju = d.B_stage;
    } else {
      const Matrix& Jx_prev = d.Jx[1 - current];
      const Matrix& Ju_prev = d.Ju[1 - current];
      Jx.noalias() = stage_offset[i] * (d.A_stage * Jx_prev);
      Jx += d.A_stage;
      Ju.noalias() = stage_offset[i] * (d.A_stage * Ju_prev);
      Ju += d.B_stage;
    }
    const double w = stage_weight[i] * dt / 6.0;
    A += w * Jx;
    B += w * Ju;
    if (i == 0) {
      d.k_sum = d.k;
    } else {
      d.k_sum += stage_weight[i] * d.k;
    }
    if (i < 3) d.x_stage = x + stage_offset[i + 1] * d.k;
    current = 1 - current;
  }
  x_next = x + (dt / 6.0) * d.k_sum;
}

}  // namespace tether
