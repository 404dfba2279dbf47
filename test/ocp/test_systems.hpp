#pragma once
// Systems and helpers shared by the ocp and mpc tests.

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "robot_server/ocp/problem.hpp"
#include "robot_server/ocp/system.hpp"

namespace tether::test {

/// x_next = A x + B u.
class LinearDiscreteSystem final : public DiscreteSystem {
 public:
  LinearDiscreteSystem(Matrix A, Matrix B) : A_(std::move(A)), B_(std::move(B)) {}
  int stateDim() const override { return static_cast<int>(A_.rows()); }
  int inputDim() const override { return static_cast<int>(B_.cols()); }
  void step(double, double, ConstVectorRef x, ConstVectorRef u, SystemData*,
            VectorRef x_next) const override {
    x_next.noalias() = A_ * x;
    x_next.noalias() += B_ * u;
  }
  void linearize(double t, double dt, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                 VectorRef x_next, MatrixRef A, MatrixRef B) const override {
    step(t, dt, x, u, data, x_next);
    A = A_;
    B = B_;
  }

 private:
  Matrix A_, B_;
};

/// Damped pendulum, x = (theta, omega), theta = 0 hanging down; u = (torques...) summed through
/// input_map (1 x nu): m l^2 domega/dt = input_map u - m g l sin(theta) - b omega.
class Pendulum final : public ContinuousSystem {
 public:
  explicit Pendulum(Eigen::RowVectorXd input_map = Eigen::RowVectorXd::Ones(1))
      : input_map_(std::move(input_map)) {}
  int stateDim() const override { return 2; }
  int inputDim() const override { return static_cast<int>(input_map_.size()); }
  void flow(double, ConstVectorRef x, ConstVectorRef u, SystemData*,
            VectorRef dxdt) const override {
    const double inertia = mass_ * length_ * length_;
    dxdt(0) = x(1);
    dxdt(1) = (input_map_.dot(u) - mass_ * gravity_ * length_ * std::sin(x(0)) - damping_ * x(1)) /
              inertia;
  }
  void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data, VectorRef dxdt,
                 MatrixRef A, MatrixRef B) const override {
    flow(t, x, u, data, dxdt);
    const double inertia = mass_ * length_ * length_;
    A << 0.0, 1.0, -mass_ * gravity_ * length_ * std::cos(x(0)) / inertia, -damping_ / inertia;
    B.row(0).setZero();
    B.row(1) = input_map_ / inertia;
  }

 private:
  Eigen::RowVectorXd input_map_;
  double mass_ = 1.0, length_ = 1.0, gravity_ = 9.81, damping_ = 0.1;
};

/// Point mass on a line: x = (p, v), dv/dt = u. max_input: its actuator model is defined only
/// within |u| <= max_input (NaN beyond, as a model evaluated outside its range).
class DoubleIntegrator final : public ContinuousSystem {
 public:
  explicit DoubleIntegrator(double max_input = std::numeric_limits<double>::infinity())
      : max_input_(max_input) {}
  int stateDim() const override { return 2; }
  int inputDim() const override { return 1; }
  void flow(double, ConstVectorRef x, ConstVectorRef u, SystemData*,
            VectorRef dxdt) const override {
    dxdt(0) = x(1);
    dxdt(1) = std::abs(u(0)) <= max_input_ ? u(0) : std::numeric_limits<double>::quiet_NaN();
  }
  void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data, VectorRef dxdt,
                 MatrixRef A, MatrixRef B) const override {
    flow(t, x, u, data, dxdt);
    A << 0.0, 1.0, 0.0, 0.0;
    B << 0.0, 1.0;
  }

 private:
  double max_input_;
};

/// The benchmark's synthetic system: random but stable, nonlinear, with dense Jacobians:
///   dx/dt = -3 x + 0.5 W tanh(S x + T u) + B0 u,
/// W, S (nx x nx), T, B0 (nx x nu) with N(0, 1/n) entries (spectral norms ~2), so the Jacobian
/// -3 I + 0.5 W diag(sech^2) S is dominated by the decay. Scratch lives in its SystemData.
class DenseTanhSystem final : public ContinuousSystem {
 public:
  DenseTanhSystem(int nx, int nu, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    auto random = [&](int rows, int cols, double scale) {
      Matrix M(rows, cols);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) M(i, j) = scale * normal(rng);
      }
      return M;
    };
    W_ = random(nx, nx, 0.5 / std::sqrt(double(nx)));
    S_ = random(nx, nx, 1.0 / std::sqrt(double(nx)));
    T_ = random(nx, nu, 1.0 / std::sqrt(double(nu)));
    B0_ = random(nx, nu, 1.0 / std::sqrt(double(nu)));
  }
  int stateDim() const override { return static_cast<int>(W_.rows()); }
  int inputDim() const override { return static_cast<int>(T_.cols()); }
  std::unique_ptr<SystemData> createData(SharedData* = nullptr) const override {
    auto data = std::make_unique<Data>();
    data->z.resize(stateDim());
    data->s.resize(stateDim());
    data->W_d.resize(stateDim(), stateDim());
    return data;
  }
  void flow(double, ConstVectorRef x, ConstVectorRef u, SystemData* data,
            VectorRef dxdt) const override {
    Data& d = *static_cast<Data*>(data);
    d.z.noalias() = S_ * x;
    d.z.noalias() += T_ * u;
    d.s = d.z.array().tanh().matrix();
    dxdt.noalias() = W_ * d.s;
    dxdt.noalias() += B0_ * u;
    dxdt -= decay_ * x;
  }
  void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data, VectorRef dxdt,
                 MatrixRef A, MatrixRef B) const override {
    flow(t, x, u, data, dxdt);
    Data& d = *static_cast<Data*>(data);
    d.s = (1.0 - d.s.array().square()).matrix();  // sech^2 = 1 - tanh^2
    d.W_d.noalias() = W_ * d.s.asDiagonal();
    A.noalias() = d.W_d * S_;
    A.diagonal().array() -= decay_;
    B.noalias() = d.W_d * T_;
    B += B0_;
  }

 private:
  struct Data final : SystemData {
    Vector z, s;
    Matrix W_d;
  };
  Matrix W_, S_, T_, B0_;
  double decay_ = 3.0;
};

inline Matrix randomMatrix(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Matrix M(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) M(i, j) = uniform(rng);
  }
  return M;
}

/// Central finite-difference Jacobian of f: R^n -> R^m at z.
template <typename F>
Matrix finiteDifferenceJacobian(F&& f, const Vector& z, int m, double h = 1e-6) {
  Matrix J(m, z.size());
  for (int j = 0; j < z.size(); ++j) {
    Vector zp = z, zm = z;
    zp(j) += h;
    zm(j) -= h;
    J.col(j) = (f(zp) - f(zm)) / (2.0 * h);
  }
  return J;
}

}  // namespace tether::test
