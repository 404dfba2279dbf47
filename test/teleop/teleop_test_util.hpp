#pragma once
// Central finite differences of systems, costs and constraints, shared by the teleop tests.

#include <algorithm>
#include <cmath>
#include <functional>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "common/model/robot_setup.hpp"
#include "robot_server/ocp/constraint.hpp"
#include "robot_server/ocp/cost.hpp"
#include "robot_server/ocp/ddp_solver.hpp"
#include "robot_server/ocp/problem.hpp"
#include "robot_server/ocp/quadratic_model.hpp"
#include "robot_server/ocp/system.hpp"
#include "robot_server/teleop/legged_constraints.hpp"

namespace tether::test {

/// The shipped robots (deploy/robots, each with its profile), built once per test process.
inline const RobotSetup& quadrupedSetup() {
  static const RobotSetup robot = loadRobotSetup("deploy/robots/quadruped_manipulator.urdf", "");
  return robot;
}
inline const RobotSetup& armSetup() {
  static const RobotSetup robot = loadRobotSetup("deploy/robots/arm_fixed_base.urdf", "");
  return robot;
}

/// A nonlinear 2-state system to wrap: x0' = sin(x1) u1, x1' = x0 x1 + u0.
class Nonlinear final : public ContinuousSystem {
 public:
  int stateDim() const override { return 2; }
  int inputDim() const override { return 2; }
  void flow(double, ConstVectorRef x, ConstVectorRef u, SystemData*,
            VectorRef dxdt) const override {
    dxdt(0) = std::sin(x(1)) * u(1);
    dxdt(1) = x(0) * x(1) + u(0);
  }
  void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data, VectorRef dxdt,
                 MatrixRef A, MatrixRef B) const override {
    flow(t, x, u, data, dxdt);
    A << 0.0, std::cos(x(1)) * u(1), x(1), x(0);
    B << 0.0, std::sin(x(1)), 1.0, 0.0;
  }
};

/// Rolls the solver's optimized inputs open loop through the dynamics from x (which ends as the
/// last state) and returns the smallest cage clearance along the way, x included.
inline double rolloutMinCageDistance(const DiscreteSystem& dynamics, const DdpSolver& solver,
                                     const SelfCollisionConstraint& self_collision, Vector& x) {
  auto data = dynamics.createData();
  Vector x_next(x.size());
  const int cage = self_collision.findObstacle("lidar_cage");
  double min_clearance = self_collision.minClearance(x, cage);
  for (int n = 0; n < solver.numNodes(); ++n) {
    dynamics.step(solver.times()(n), solver.timeStep(), x, solver.inputs().col(n), data.get(),
                  x_next);
    x = x_next;
    min_clearance = std::min(min_clearance, self_collision.minClearance(x, cage));
  }
  return min_clearance;
}

/// Jacobian of f: R^n -> R^m at z by central differences.
inline Matrix centralJacobian(const std::function<Vector(const Vector&)>& f, const Vector& z,
                              double eps = 1e-6) {
  const Vector f0 = f(z);
  Matrix J(f0.size(), z.size());
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    Vector zp = z, zm = z;
    zp(i) += eps;
    zm(i) -= eps;
    J.col(i) = (f(zp) - f(zm)) / (2.0 * eps);
  }
  return J;
}

/// Gradient of a stage cost with respect to (x, u) by central differences.
inline Vector costGradient(const StageCost& cost, double t, const Vector& x, const Vector& u,
                           double eps = 1e-6) {
  const Eigen::Index nx = x.size();
  Vector z(nx + u.size());
  z << x, u;
  const std::unique_ptr<TermData> data = cost.createData();
  auto f = [&](const Vector& zz) {
    Vector out(1);
    out(0) = cost.value(t, zz.head(nx), zz.tail(u.size()), *data);
    return out;
  };
  return centralJacobian(f, z, eps).transpose();
}

/// [dg/dx, dg/du] of a constraint by central differences.
inline Matrix constraintJacobian(const StateInputConstraint& c, double t, const Vector& x,
                                 const Vector& u, double eps = 1e-6) {
  const Eigen::Index nx = x.size();
  Vector z(nx + u.size());
  z << x, u;
  const std::unique_ptr<TermData> data = c.createData();
  auto f = [&](const Vector& zz) {
    Vector g(c.dim());
    c.value(t, zz.head(nx), zz.tail(u.size()), *data, g);
    return g;
  };
  return centralJacobian(f, z, eps);
}

/// [dg/dx, dg/du] of a constraint from its own linearApproximation (to compare with the above).
inline Matrix analyticConstraintJacobian(const StateInputConstraint& c, double t, const Vector& x,
                                         const Vector& u) {
  Vector g(c.dim());
  Matrix gx(c.dim(), x.size()), gu(c.dim(), u.size());
  c.linearApproximation(t, x, u, *c.createData(), g, gx, gu);
  Matrix J(c.dim(), x.size() + u.size());
  J << gx, gu;
  return J;
}

/// [A, B] of a discrete system by central differences.
inline Matrix discreteJacobian(const DiscreteSystem& s, double t, double dt, const Vector& x,
                               const Vector& u, double eps = 1e-6) {
  auto data = s.createData();
  const Eigen::Index nx = x.size();
  Vector z(nx + u.size());
  z << x, u;
  auto f = [&](const Vector& zz) {
    Vector x_next(s.stateDim());
    s.step(t, dt, zz.head(nx), zz.tail(u.size()), data.get(), x_next);
    return x_next;
  };
  return centralJacobian(f, z, eps);
}

/// [A, B] of a continuous system by central differences.
inline Matrix continuousJacobian(const ContinuousSystem& s, double t, const Vector& x,
                                 const Vector& u, double eps = 1e-6) {
  auto data = s.createData();
  const Eigen::Index nx = x.size();
  Vector z(nx + u.size());
  z << x, u;
  auto f = [&](const Vector& zz) {
    Vector dxdt(s.stateDim());
    s.flow(t, zz.head(nx), zz.tail(u.size()), data.get(), dxdt);
    return dxdt;
  };
  return centralJacobian(f, z, eps);
}

/// Every stage cost of the problem at (x, u): its quadratic model's value equals value(), its
/// gradient matches central differences, and its Gauss-Newton Hessian is symmetric and positive
/// semi-definite.
inline void expectStageCostModelsMatchFiniteDifferences(const OptimalControlProblem& problem,
                                                        const Vector& x, const Vector& u) {
  for (const StageCostTerm& c : problem.stageCosts()) {
    QuadraticModel model(problem.stateDim(), problem.inputDim());
    c.term->addQuadraticApproximation(0.0, x, u, 1.0, *c.term->createData(), model);
    EXPECT_NEAR(model.value, c.term->value(0.0, x, u, *c.term->createData()), 1e-12) << c.name;
    Vector grad(problem.stateDim() + problem.inputDim());
    grad << model.dx, model.du;
    const Vector fd = costGradient(*c.term, 0.0, x, u);
    EXPECT_LT((grad - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.norm())) << c.name;
    EXPECT_LT((model.dxx - model.dxx.transpose()).cwiseAbs().maxCoeff(), 1e-12) << c.name;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix>(model.dxx).eigenvalues().minCoeff(), -1e-9)
        << c.name;
  }
}

}  // namespace tether::test
