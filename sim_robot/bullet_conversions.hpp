#pragma once
// Conversions between Eigen/Transform and Bullet's vectors, quaternions and transforms.

#include <LinearMath/btTransform.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/se3.hpp"

namespace tether {

inline btVector3 toBt(const Eigen::Vector3d& v) {
  return btVector3(v.x(), v.y(), v.z());
}
inline Eigen::Vector3d toEigen(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}
inline btQuaternion toBt(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}
inline btTransform toBt(const Transform& t) {
  return btTransform(toBt(t.rotation), toBt(t.translation));
}
inline Transform toTransform(const btTransform& t) {
  Transform out;
  const btQuaternion q = t.getRotation();
  out.rotation = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation = toEigen(t.getOrigin());
  return out;
}

}  // namespace tether
