// SO(3) in rotation-vector coordinates: Exp, Log and the left Jacobian with its inverse.

#include <cmath>

#include "common/rotations.hpp"

namespace tether {
namespace {

// Below this angle the SO(3) coefficients come from their Taylor series (truncation ~2e-16 at the
// switch: machine epsilon).
constexpr double kSeriesAngle = 1e-2;

}  // namespace

Eigen::Matrix3d so3Exp(const Eigen::Vector3d& phi) {
  const double th = phi.norm();
  const double th2 = th * th;
  double a, b;  // sin(th) / th, (1 - cos th) / th^2
  if (th < kSeriesAngle) {
    a = 1.0 - th2 / 6.0 + th2 * th2 / 120.0;
    b = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
  } else {
    const double s = std::sin(0.5 * th);
    a = std::sin(th) / th;
    b = 2.0 * s * s / th2;
  }
  const Eigen::Matrix3d K = skew(phi);
  return Eigen::Matrix3d::Identity() + a * K + b * (K * K);
}

Eigen::Vector3d so3Log(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm(), w = q.w();
  // phi = 2 atan2(s, w) v / s; for small s, atan2(s, w) / s = (1 - (s/w)^2 / 3) / w.
  double k;
  if (s < 1e-6) {
    const double r = s / w;
    k = 2.0 * (1.0 - r * r / 3.0) / w;
  } else {
    k = 2.0 * std::atan2(s, w) / s;
  }
  return k * v;
}

Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& phi) {
  const double th = phi.norm();
  const double th2 = th * th;
  double b, c;  // (1 - cos th) / th^2, (th - sin th) / th^3
  if (th < kSeriesAngle) {
    b = 0.5 - th2 / 24.0 + th2 * th2 / 720.0;
    c = 1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0;
  } else {
    const double s = std::sin(0.5 * th);
    b = 2.0 * s * s / th2;
    c = (th - std::sin(th)) / (th2 * th);
  }
  const Eigen::Matrix3d K = skew(phi);
  return Eigen::Matrix3d::Identity() + b * K + c * (K * K);
}

Eigen::Matrix3d so3LeftJacobianInverse(const Eigen::Vector3d& phi) {
  const double th = phi.norm();
  const double th2 = th * th;
  double d;  // 1/th^2 - cot(th/2) / (2 th)
  if (th < kSeriesAngle) {
    d = 1.0 / 12.0 + th2 / 720.0 + th2 * th2 / 30240.0;
  } else {
    d = 1.0 / th2 - 0.5 / (th * std::tan(0.5 * th));
  }
  const Eigen::Matrix3d K = skew(phi);
  return Eigen::Matrix3d::Identity() - 0.5 * K + d * (K * K);
}

}  // namespace tether
