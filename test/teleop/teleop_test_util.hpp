#pragma once
// Central finite differences of systems, costs and constraints, shared by the teleop tests.

#include <functional>

#include "robot_server/ocp/constraint.hpp"
#include "robot_server/ocp/cost.hpp"
#include "robot_server/ocp/system.hpp"

namespace tether::test {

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
  auto f = [&](const Vector& zz) {
    Vector out(1);
    out(0) = cost.value(t, zz.head(nx), zz.tail(u.size()));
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
  auto f = [&](const Vector& zz) {
    Vector g(c.dim());
    c.value(t, zz.head(nx), zz.tail(u.size()), g);
    return g;
  };
  return centralJacobian(f, z, eps);
}

/// [dg/dx, dg/du] of a constraint from its own linearApproximation (to compare with the above).
inline Matrix analyticConstraintJacobian(const StateInputConstraint& c, double t, const Vector& x,
                                         const Vector& u) {
  Vector g(c.dim());
  Matrix gx(c.dim(), x.size()), gu(c.dim(), u.size());
  c.linearApproximation(t, x, u, g, gx, gu);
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

}  // namespace tether::test
