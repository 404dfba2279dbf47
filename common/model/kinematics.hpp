#pragma once
// Forward kinematics, frame placements, frame Jacobians and the centre of mass, templated on the
// scalar (double is instantiated once in kinematics.cpp; AutoDiff scalars give derivatives).

#include <Eigen/Core>

#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"

namespace tether {

template <typename Scalar>
using ConfigRef = const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>&;

namespace detail {

template <typename Scalar>
TransformT<Scalar> castTransform(const Transform& t) {
  TransformT<Scalar> out;
  out.rotation = t.rotation.template cast<Scalar>();
  out.translation = t.translation.template cast<Scalar>();
  return out;
}

/// T_parent_body of body i at coordinate q_i.
template <typename Scalar>
TransformT<Scalar> jointTransform(const RobotModel& model, int i, const Scalar& q_i) {
  using std::cos;
  using std::sin;
  const Transform& placement = model.joint_placement[i];
  const Vector3T<Scalar> axis = model.axis[i].template cast<Scalar>();
  TransformT<Scalar> out;
  if (model.joint_type[i] == JointType::kPrismatic) {
    out.rotation = placement.rotation.template cast<Scalar>();
    out.translation = placement.translation.template cast<Scalar>() + out.rotation * (axis * q_i);
    return out;
  }
  const Scalar c = cos(q_i), s = sin(q_i);
  const Matrix3T<Scalar> joint_rotation = c * Matrix3T<Scalar>::Identity() + s * skew(axis) +
                                          (Scalar(1) - c) * (axis * axis.transpose());
  out.rotation = placement.rotation.template cast<Scalar>() * joint_rotation;
  out.translation = placement.translation.template cast<Scalar>();
  return out;
}

}  // namespace detail

/// Body placements and world motion subspaces at q (data.body_placement, data.motion_subspace).
template <typename Scalar>
void forwardKinematics(const RobotModel& model, RobotDataTpl<Scalar>& data,
                       ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q) {
  for (int i = 0; i < model.numBodies(); ++i) {
    const TransformT<Scalar> local = detail::jointTransform(model, i, q(i));
    const int p = model.parent[i];
    data.body_placement[i] = p < 0 ? local : data.body_placement[p] * local;
    const TransformT<Scalar>& placement = data.body_placement[i];
    const Vector3T<Scalar> axis_world = placement.rotation * model.axis[i].template cast<Scalar>();
    Vector6T<Scalar>& S = data.motion_subspace[i];
    if (model.joint_type[i] == JointType::kPrismatic) {
      S.template head<3>().setZero();
      S.template tail<3>() = axis_world;
    } else {
      S.template head<3>() = axis_world;
      S.template tail<3>() = placement.translation.cross(axis_world);
    }
  }
}

/// data.frame_placement from the body placements (after forwardKinematics).
template <typename Scalar>
void updateFramePlacements(const RobotModel& model, RobotDataTpl<Scalar>& data) {
  for (int k = 0; k < model.numFrames(); ++k) {
    const Frame& frame = model.frames[k];
    const TransformT<Scalar> placement = detail::castTransform<Scalar>(frame.placement);
    data.frame_placement[k] =
        frame.body < 0 ? placement : data.body_placement[frame.body] * placement;
  }
}

/// The world-aligned Jacobian of frame k at its origin, (linear; angular) x nv, after
/// forwardKinematics and updateFramePlacements: [v_frame; omega_world] = J v.
template <typename Scalar>
const typename RobotDataTpl<Scalar>::Matrix6X& frameJacobian(const RobotModel& model,
                                                             RobotDataTpl<Scalar>& data, int k) {
  typename RobotDataTpl<Scalar>::Matrix6X& J = data.frame_jacobian[k];
  const int body = model.frames[k].body;
  if (body < 0) return J;  // welded to the world: stays zero
  const Vector3T<Scalar>& p = data.frame_placement[k].translation;
  for (const int j : model.supports[body]) {
    const Vector6T<Scalar>& S = data.motion_subspace[j];
    J.template block<3, 1>(0, j) = S.template tail<3>() + S.template head<3>().cross(p);
    J.template block<3, 1>(3, j) = S.template head<3>();
  }
  return J;
}

/// Every frame's placement and Jacobian at q.
template <typename Scalar>
void computeFrameJacobians(const RobotModel& model, RobotDataTpl<Scalar>& data,
                           ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q) {
  forwardKinematics(model, data, q);
  updateFramePlacements(model, data);
  for (int k = 0; k < model.numFrames(); ++k) frameJacobian(model, data, k);
}

/// World centre of mass of the moving bodies at q (data.com, data.total_mass).
template <typename Scalar>
const Vector3T<Scalar>& centerOfMass(const RobotModel& model, RobotDataTpl<Scalar>& data,
                                     ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q) {
  forwardKinematics(model, data, q);
  Scalar mass(0);
  Vector3T<Scalar> first_moment = Vector3T<Scalar>::Zero();
  for (int i = 0; i < model.numBodies(); ++i) {
    const BodyInertia& body = model.inertia[i];
    const Scalar m(body.mass);
    mass += m;
    first_moment += m * data.body_placement[i].transformPoint(body.com.template cast<Scalar>());
  }
  data.total_mass = mass;
  data.com = first_moment / mass;
  return data.com;
}

extern template void forwardKinematics<double>(const RobotModel&, RobotData&, ConfigRef<double>);
extern template void updateFramePlacements<double>(const RobotModel&, RobotData&);
extern template const RobotData::Matrix6X& frameJacobian<double>(const RobotModel&, RobotData&,
                                                                 int);
extern template void computeFrameJacobians<double>(const RobotModel&, RobotData&,
                                                   ConfigRef<double>);
extern template const Eigen::Vector3d& centerOfMass<double>(const RobotModel&, RobotData&,
                                                            ConfigRef<double>);

}  // namespace tether
