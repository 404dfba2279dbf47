#include "operator_station/teleop/position_coupling.hpp"

#include <stdexcept>

#include "common/rotations.hpp"

namespace tether {

PositionCoupling::PositionCoupling(CouplingParameters parameters) : parameters_(parameters) {
  if (!(parameters_.scale > 0)) throw std::invalid_argument("position coupling: scale must be > 0");
  const Eigen::Matrix3d& R = parameters_.device_to_robot;
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    throw std::invalid_argument("position coupling: device_to_robot must be a rotation matrix");
  }
  if ((parameters_.target_min_robot.array() > parameters_.target_max_robot.array()).any()) {
    throw std::invalid_argument("position coupling: workspace limits min must be <= max");
  }
  if (!(parameters_.rotation_scale > 0)) {
    throw std::invalid_argument("position coupling: rotation_scale must be > 0");
  }
}

void PositionCoupling::reset(const Eigen::Vector3d& x_d_robot) {
  target_ = {};
  target_.x_d =
      x_d_robot.cwiseMax(parameters_.target_min_robot).cwiseMin(parameters_.target_max_robot);
  x_d0_ = target_.x_d;
}

void PositionCoupling::engage(const Eigen::Vector3d& x_h, const Eigen::Vector3d& ee_robot) {
  x_h0_ = x_h;
  x_d0_ = parameters_.reanchor == ReanchorSource::kLastTarget ? target_.x_d : ee_robot;
}

const TargetRobotFrame& PositionCoupling::update(const Eigen::Vector3d& x_h,
                                                 const Eigen::Vector3d& v_h, bool engaged) {
  if (!engaged) {
    target_.v_d.setZero();
    return target_;
  }
  const Eigen::Matrix3d& R_rh = parameters_.device_to_robot;
  const Eigen::Vector3d unclamped = x_d0_ + parameters_.scale * (R_rh * (x_h - x_h0_));
  target_.x_d =
      unclamped.cwiseMax(parameters_.target_min_robot).cwiseMin(parameters_.target_max_robot);
  target_.v_d = parameters_.scale * (R_rh * v_h);
  target_.limited = false;
  for (int i = 0; i < 3; ++i) {
    if (target_.x_d(i) != unclamped(i)) {
      target_.v_d(i) = 0.0;  // held at the limit: the target does not move along this axis
      target_.limited = true;
    }
  }
  return target_;
}

OrientationCoupling::OrientationCoupling(CouplingParameters parameters) : parameters_(parameters) {
  if (!(parameters_.rotation_scale > 0)) {
    throw std::invalid_argument("orientation coupling: rotation_scale must be > 0");
  }
}

void OrientationCoupling::reset(const Eigen::Matrix3d& R_d_robot) {
  target_ = {};
  target_.R_d = R_d_robot;
  R_d0_ = R_d_robot;
  anchored_ = false;
}

void OrientationCoupling::engage(const Eigen::Quaterniond& R_h, const Eigen::Matrix3d& ee_robot) {
  R_h0_ = R_h.normalized().toRotationMatrix();
  R_d0_ = parameters_.reanchor == ReanchorSource::kLastTarget ? target_.R_d : ee_robot;
  anchored_ = true;
}

const OrientationTargetRobotFrame& OrientationCoupling::update(const Eigen::Quaterniond& R_h,
                                                               const Eigen::Vector3d& omega_h,
                                                               bool engaged) {
  if (!engaged || !anchored_) {
    target_.omega_d.setZero();
    return target_;
  }
  const Eigen::Matrix3d& R_rh = parameters_.device_to_robot;
  const double s = parameters_.rotation_scale;
  const Eigen::Matrix3d turn =
      R_rh * (R_h.normalized().toRotationMatrix() * R_h0_.transpose()) * R_rh.transpose();
  const Eigen::Vector3d omega_r = R_rh * omega_h;
  if (s == 1.0) {
    target_.R_d = turn * R_d0_;
    target_.omega_d = omega_r;
    return target_;
  }
  const Eigen::Vector3d phi = so3Log(turn);
  target_.R_d = so3Exp(s * phi) * R_d0_;
  target_.omega_d = s * (so3LeftJacobian(s * phi) * (so3LeftJacobianInverse(phi) * omega_r));
  return target_;
}

}  // namespace tether
