#pragma once
// Rigid transforms (SE(3)) and the robot's yaw frame F_r of the paper.

#include <Eigen/Core>

#include "common/rotations.hpp"

namespace tether {

/// A rigid transform T_ab: maps coordinates in frame b to frame a (p_a = R * p_b + translation).
template <typename Scalar>
struct TransformT {
  Matrix3T<Scalar> rotation = Matrix3T<Scalar>::Identity();
  Vector3T<Scalar> translation = Vector3T<Scalar>::Zero();

  static TransformT identity() { return TransformT{}; }

  Vector3T<Scalar> transformPoint(const Vector3T<Scalar>& p) const {
    return rotation * p + translation;
  }

  TransformT inverse() const {
    TransformT inv;
    inv.rotation = rotation.transpose();
    inv.translation = -(inv.rotation * translation);
    return inv;
  }

  /// Composition: (T_ab * T_bc) = T_ac.
  TransformT operator*(const TransformT& other) const {
    TransformT out;
    out.rotation = rotation * other.rotation;
    out.translation = rotation * other.translation + translation;
    return out;
  }

  Eigen::Matrix<Scalar, 4, 4> matrix() const {
    Eigen::Matrix<Scalar, 4, 4> m = Eigen::Matrix<Scalar, 4, 4>::Identity();
    m.template topLeftCorner<3, 3>() = rotation;
    m.template topRightCorner<3, 1>() = translation;
    return m;
  }
};

using Transform = TransformT<double>;

/// The paper's robot frame F_r: origin at the base position projected onto the ground plane
/// z = ground_height, z axis up, x axis along the base's heading (yaw only).
inline Transform yawFrame(const Transform& base_in_world, double ground_height = 0.0) {
  const double yaw = rotationToEulerZyx<double>(base_in_world.rotation)(0);
  Transform frame;
  frame.rotation = eulerZyxToRotation<double>(Eigen::Vector3d(yaw, 0.0, 0.0));
  frame.translation =
      Eigen::Vector3d(base_in_world.translation.x(), base_in_world.translation.y(), ground_height);
  return frame;
}

}  // namespace tether
