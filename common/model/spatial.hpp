#pragma once
// Spatial vectors and inertias in the world frame, at the world origin (Featherstone's
// convention: motion = (angular; linear), force = (torque; force)), templated on the scalar.

#include <Eigen/Core>

#include "common/rotations.hpp"

namespace tether {

template <typename Scalar>
using Vector6T = Eigen::Matrix<Scalar, 6, 1>;

/// Spatial cross product for motions: v x m.
template <typename Scalar>
Vector6T<Scalar> motionCross(const Vector6T<Scalar>& v, const Vector6T<Scalar>& m) {
  const Vector3T<Scalar> w = v.template head<3>(), u = v.template tail<3>();
  Vector6T<Scalar> out;
  out.template head<3>() = w.cross(m.template head<3>());
  out.template tail<3>() = w.cross(m.template tail<3>()) + u.cross(m.template head<3>());
  return out;
}

/// Spatial cross product for forces: v x* f.
template <typename Scalar>
Vector6T<Scalar> forceCross(const Vector6T<Scalar>& v, const Vector6T<Scalar>& f) {
  const Vector3T<Scalar> w = v.template head<3>(), u = v.template tail<3>();
  Vector6T<Scalar> out;
  out.template head<3>() = w.cross(f.template head<3>()) + u.cross(f.template tail<3>());
  out.template tail<3>() = w.cross(f.template tail<3>());
  return out;
}

/// A rigid body's (or a composite's) spatial inertia about the world origin: mass m, first
/// moment m c and rotational inertia about the origin, all world-aligned. Sums are composites.
template <typename Scalar>
struct WorldInertiaT {
  Scalar mass = Scalar(0);
  Vector3T<Scalar> first_moment = Vector3T<Scalar>::Zero();
  Matrix3T<Scalar> inertia_origin = Matrix3T<Scalar>::Zero();

  WorldInertiaT& operator+=(const WorldInertiaT& other) {
    mass += other.mass;
    first_moment += other.first_moment;
    inertia_origin += other.inertia_origin;
    return *this;
  }

  /// Spatial momentum (angular about the origin; linear) of the body moving with motion v.
  Vector6T<Scalar> apply(const Vector6T<Scalar>& v) const {
    const Vector3T<Scalar> w = v.template head<3>(), u = v.template tail<3>();
    Vector6T<Scalar> f;
    f.template head<3>() = inertia_origin * w + first_moment.cross(u);
    f.template tail<3>() = mass * u - first_moment.cross(w);
    return f;
  }
};

}  // namespace tether
