#pragma once
// Joint-space and centroidal dynamics: mass matrix (CRBA), inverse dynamics (RNEA) with external
// wrenches, nonlinear effects, gravity, and the centroidal momentum matrix A(q) = [A_b, A_j].
// All with respect to v = dq/dt (Euler-angle rates for a floating base). Templated on the scalar;
// double is instantiated once in dynamics.cpp.

#include <span>

#include <Eigen/Core>

#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"

namespace tether {

/// An external wrench on a frame: (force; torque) world-aligned, torque about the frame origin.
template <typename Scalar>
struct FrameWrenchT {
  int frame = -1;
  Vector6T<Scalar> wrench_world = Vector6T<Scalar>::Zero();
};
using FrameWrench = FrameWrenchT<double>;

namespace detail {

/// data.body_inertia in the world frame (after forwardKinematics).
template <typename Scalar>
void updateBodyInertias(const RobotModel& model, RobotDataTpl<Scalar>& data) {
  for (int i = 0; i < model.numBodies(); ++i) {
    const BodyInertia& body = model.inertia[i];
    const TransformT<Scalar>& placement = data.body_placement[i];
    const Scalar m(body.mass);
    const Vector3T<Scalar> c = placement.transformPoint(body.com.template cast<Scalar>());
    WorldInertiaT<Scalar>& out = data.body_inertia[i];
    out.mass = m;
    out.first_moment = m * c;
    out.inertia_origin = placement.rotation * body.inertia_com.template cast<Scalar>() *
                             placement.rotation.transpose() +
                         m * (c.squaredNorm() * Matrix3T<Scalar>::Identity() - c * c.transpose());
  }
}

/// data.composite_inertia: each body and its descendants (after updateBodyInertias).
template <typename Scalar>
void updateCompositeInertias(const RobotModel& model, RobotDataTpl<Scalar>& data) {
  for (int i = 0; i < model.numBodies(); ++i) data.composite_inertia[i] = data.body_inertia[i];
  for (int i = model.numBodies() - 1; i >= 0; --i) {
    const int p = model.parent[i];
    if (p >= 0) data.composite_inertia[p] += data.composite_inertia[i];
  }
}

}  // namespace detail

/// The joint-space mass matrix M(q) (data.mass_matrix, full symmetric), composite-rigid-body.
template <typename Scalar>
const typename RobotDataTpl<Scalar>::MatrixX& crba(
    const RobotModel& model, RobotDataTpl<Scalar>& data,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q) {
  forwardKinematics(model, data, q);
  detail::updateBodyInertias(model, data);
  detail::updateCompositeInertias(model, data);
  for (int i = 0; i < model.numBodies(); ++i) {
    const Vector6T<Scalar> F = data.composite_inertia[i].apply(data.motion_subspace[i]);
    for (const int j : model.supports[i]) {
      const Scalar m_ij = data.motion_subspace[j].dot(F);
      data.mass_matrix(i, j) = m_ij;
      data.mass_matrix(j, i) = m_ij;
    }
  }
  return data.mass_matrix;
}

/// Inverse dynamics: tau = M(q) a + h(q, v) - sum_k J_k(q)^T w_k (data.tau), recursive
/// Newton-Euler in the world frame; gravity is model.gravity_world.
template <typename Scalar>
const typename RobotDataTpl<Scalar>::VectorX& rnea(
    const RobotModel& model, RobotDataTpl<Scalar>& data,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> v,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> a,
    std::span<const FrameWrenchT<Scalar>> external_wrenches = {}) {
  forwardKinematics(model, data, q);
  detail::updateBodyInertias(model, data);
  Vector6T<Scalar> root_acceleration = Vector6T<Scalar>::Zero();
  root_acceleration.template tail<3>() = -model.gravity_world.template cast<Scalar>();
  for (int i = 0; i < model.numBodies(); ++i) {
    const int p = model.parent[i];
    const Vector6T<Scalar>& S = data.motion_subspace[i];
    const Vector6T<Scalar> joint_velocity = S * v(i);
    Vector6T<Scalar>& vel = data.body_velocity[i];
    Vector6T<Scalar>& acc = data.body_acceleration[i];
    vel = p < 0 ? joint_velocity : Vector6T<Scalar>(data.body_velocity[p] + joint_velocity);
    acc = (p < 0 ? root_acceleration : data.body_acceleration[p]) + S * a(i) +
          motionCross(vel, joint_velocity);
    const WorldInertiaT<Scalar>& I = data.body_inertia[i];
    data.body_force[i] = I.apply(acc) + forceCross(vel, I.apply(vel));
  }
  for (const FrameWrenchT<Scalar>& external : external_wrenches) {
    const Frame& frame = model.frames[external.frame];
    if (frame.body < 0) continue;  // on the world: no effect on the joints
    const int body = frame.body;
    const Vector3T<Scalar> p = data.body_placement[body].transformPoint(
        frame.placement.translation.template cast<Scalar>());
    const Vector3T<Scalar> force = external.wrench_world.template head<3>();
    data.body_force[body].template head<3>() -=
        external.wrench_world.template tail<3>() + p.cross(force);
    data.body_force[body].template tail<3>() -= force;
  }
  for (int i = model.numBodies() - 1; i >= 0; --i) {
    data.tau(i) = data.motion_subspace[i].dot(data.body_force[i]);
    const int p = model.parent[i];
    if (p >= 0) data.body_force[p] += data.body_force[i];
  }
  return data.tau;
}

/// Centroidal momentum matrix A(q) (data.centroidal_momentum_matrix, 6 x nv, linear rows then
/// angular about the CoM) and h_com = A(q) v (data.centroidal_momentum); also fills data.com,
/// data.total_mass and data.com_jacobian (the linear rows over the mass).
template <typename Scalar>
const typename RobotDataTpl<Scalar>::Matrix6X& ccrba(
    const RobotModel& model, RobotDataTpl<Scalar>& data,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> v) {
  forwardKinematics(model, data, q);
  detail::updateBodyInertias(model, data);
  detail::updateCompositeInertias(model, data);
  Scalar mass(0);
  Vector3T<Scalar> first_moment = Vector3T<Scalar>::Zero();
  for (int i = 0; i < model.numBodies(); ++i) {
    if (model.parent[i] >= 0) continue;
    mass += data.composite_inertia[i].mass;
    first_moment += data.composite_inertia[i].first_moment;
  }
  data.total_mass = mass;
  data.com = first_moment / mass;
  auto& A = data.centroidal_momentum_matrix;
  for (int i = 0; i < model.numBodies(); ++i) {
    const Vector6T<Scalar> F = data.composite_inertia[i].apply(data.motion_subspace[i]);
    const Vector3T<Scalar> linear = F.template tail<3>();
    A.template block<3, 1>(0, i) = linear;
    A.template block<3, 1>(3, i) = F.template head<3>() - data.com.cross(linear);
  }
  data.com_jacobian = A.template topRows<3>() / mass;
  data.centroidal_momentum.noalias() = A * v;
  return A;
}

/// h(q, v) = C(q, v) v + g(q) (data.tau).
template <typename Scalar>
const typename RobotDataTpl<Scalar>::VectorX& nonLinearEffects(
    const RobotModel& model, RobotDataTpl<Scalar>& data,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> v) {
  return rnea(model, data, q, v, data.zero_nv);
}

/// g(q) (data.tau).
template <typename Scalar>
const typename RobotDataTpl<Scalar>::VectorX& computeGeneralizedGravity(
    const RobotModel& model, RobotDataTpl<Scalar>& data,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q) {
  return rnea(model, data, q, data.zero_nv, data.zero_nv);
}

/// The CoM Jacobian at q (data.com_jacobian), through ccrba.
template <typename Scalar>
const typename RobotDataTpl<Scalar>::Matrix3X& jacobianCenterOfMass(
    const RobotModel& model, RobotDataTpl<Scalar>& data,
    ConfigRef<typename RobotDataTpl<Scalar>::Scalar> q) {
  ccrba(model, data, q, data.zero_nv);
  return data.com_jacobian;
}

extern template const RobotData::MatrixX& crba<double>(const RobotModel&, RobotData&,
                                                       ConfigRef<double>);
extern template const RobotData::VectorX& rnea<double>(const RobotModel&, RobotData&,
                                                       ConfigRef<double>, ConfigRef<double>,
                                                       ConfigRef<double>,
                                                       std::span<const FrameWrench>);
extern template const RobotData::VectorX& nonLinearEffects<double>(const RobotModel&, RobotData&,
                                                                   ConfigRef<double>,
                                                                   ConfigRef<double>);
extern template const RobotData::VectorX& computeGeneralizedGravity<double>(const RobotModel&,
                                                                            RobotData&,
                                                                            ConfigRef<double>);
extern template const RobotData::Matrix6X& ccrba<double>(const RobotModel&, RobotData&,
                                                         ConfigRef<double>, ConfigRef<double>);
extern template const RobotData::Matrix3X& jacobianCenterOfMass<double>(const RobotModel&,
                                                                        RobotData&,
                                                                        ConfigRef<double>);

}  // namespace tether
