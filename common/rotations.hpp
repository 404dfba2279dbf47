#pragma once
// Rotations in the paper's base coordinates: ZYX Euler angles (yaw, pitch, roll) with
// R = Rz(yaw) Ry(pitch) Rx(roll), quaternions, the map from Euler-angle rates to angular velocity
// (templated on the scalar for automatic differentiation), and SO(3)'s Exp, Log and Jacobians.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tether {

template <typename Scalar>
using Vector3T = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar>
using Matrix3T = Eigen::Matrix<Scalar, 3, 3>;

/// euler_zyx = (yaw, pitch, roll); returns Rz(yaw) Ry(pitch) Rx(roll).
template <typename Scalar>
Matrix3T<Scalar> eulerZyxToRotation(const Vector3T<Scalar>& euler_zyx) {
  using std::cos;
  using std::sin;
  const Scalar cy = cos(euler_zyx(0)), sy = sin(euler_zyx(0));
  const Scalar cp = cos(euler_zyx(1)), sp = sin(euler_zyx(1));
  const Scalar cr = cos(euler_zyx(2)), sr = sin(euler_zyx(2));
  Matrix3T<Scalar> R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

/// Inverse of eulerZyxToRotation with pitch in [-pi/2, pi/2], yaw and roll in (-pi, pi].
template <typename Scalar>
Vector3T<Scalar> rotationToEulerZyx(const Matrix3T<Scalar>& R) {
  using std::atan2;
  using std::sqrt;
  const Scalar yaw = atan2(R(1, 0), R(0, 0));
  const Scalar pitch = atan2(-R(2, 0), sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2)));
  const Scalar roll = atan2(R(2, 1), R(2, 2));
  return Vector3T<Scalar>(yaw, pitch, roll);
}

/// Angular velocity in the world frame from ZYX Euler rates: omega_world = E(euler) * euler_rates.
template <typename Scalar>
Matrix3T<Scalar> eulerZyxRatesToAngularVelocityWorld(const Vector3T<Scalar>& euler_zyx) {
  using std::cos;
  using std::sin;
  const Scalar cy = cos(euler_zyx(0)), sy = sin(euler_zyx(0));
  const Scalar cp = cos(euler_zyx(1)), sp = sin(euler_zyx(1));
  Matrix3T<Scalar> E;
  E << Scalar(0), -sy, cy * cp,  //
      Scalar(0), cy, sy * cp,    //
      Scalar(1), Scalar(0), -sp;
  return E;
}

/// Inverse of eulerZyxRatesToAngularVelocityWorld; singular at pitch = +-pi/2 (gimbal lock).
template <typename Scalar>
Matrix3T<Scalar> angularVelocityWorldToEulerZyxRates(const Vector3T<Scalar>& euler_zyx) {
  using std::cos;
  using std::sin;
  const Scalar cy = cos(euler_zyx(0)), sy = sin(euler_zyx(0));
  const Scalar cp = cos(euler_zyx(1)), sp = sin(euler_zyx(1));
  Matrix3T<Scalar> Einv;
  Einv << cy * sp / cp, sy * sp / cp, Scalar(1),  //
      -sy, cy, Scalar(0),                         //
      cy / cp, sy / cp, Scalar(0);
  return Einv;
}

/// Angular velocity in the rotated (body) frame from ZYX Euler rates: omega_body = R^T E.
template <typename Scalar>
Matrix3T<Scalar> eulerZyxRatesToAngularVelocityBody(const Vector3T<Scalar>& euler_zyx) {
  return eulerZyxToRotation(euler_zyx).transpose() * eulerZyxRatesToAngularVelocityWorld(euler_zyx);
}

inline Eigen::Quaterniond eulerZyxToQuaternion(const Eigen::Vector3d& euler_zyx) {
  return Eigen::Quaterniond(eulerZyxToRotation<double>(euler_zyx));
}

inline Eigen::Vector3d quaternionToEulerZyx(const Eigen::Quaterniond& q) {
  return rotationToEulerZyx<double>(q.normalized().toRotationMatrix());
}

/// The skew-symmetric matrix with skew(a) * b = a x b.
template <typename Scalar>
Matrix3T<Scalar> skew(const Vector3T<Scalar>& a) {
  Matrix3T<Scalar> S;
  S << Scalar(0), -a(2), a(1),  //
      a(2), Scalar(0), -a(0),   //
      -a(1), a(0), Scalar(0);
  return S;
}

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double angle) {
  angle = std::remainder(angle, 2.0 * M_PI);
  return angle <= -M_PI ? angle + 2.0 * M_PI : angle;
}

// SO(3) in rotation-vector coordinates (world-frame, i.e. left, perturbations), exact to round-off
// at every angle below pi (series near zero).

/// Exp(phi) = the rotation by |phi| about phi / |phi|.
Eigen::Matrix3d so3Exp(const Eigen::Vector3d& phi);
/// The rotation vector of R, |phi| in [0, pi].
Eigen::Vector3d so3Log(const Eigen::Matrix3d& R);
/// The left Jacobian: Exp(phi + d) = Exp(J_l(phi) d) Exp(phi) to first order in d.
Eigen::Matrix3d so3LeftJacobian(const Eigen::Vector3d& phi);
/// Its inverse: Log(Exp(e) Exp(phi)) = phi + J_l(phi)^-1 e to first order in e.
Eigen::Matrix3d so3LeftJacobianInverse(const Eigen::Vector3d& phi);

}  // namespace tether
