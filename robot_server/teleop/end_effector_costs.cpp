#include "robot_server/teleop/end_effector_costs.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "common/rotations.hpp"
#include "robot_server/ocp/target_augmentation.hpp"

namespace tether {
namespace {

void requireFrame(const FrameInState& ee, const char* who) {
  if (!ee.model) throw std::invalid_argument(std::string("teleop: ") + who + " needs a model");
  if (ee.frame < 0 || ee.frame >= ee.model->model().numFrames()) {
    throw std::invalid_argument(std::string("teleop: ") + who + ": frame index " +
                                std::to_string(ee.frame) + " is not a frame of " +
                                ee.model->model().name);
  }
  if (ee.model->model().nq > kMaxConfigurationDim) {
    throw std::invalid_argument(std::string("teleop: ") + who + ": at most " +
                                std::to_string(kMaxConfigurationDim) + " coordinates (got " +
                                std::to_string(ee.model->model().nq) + ")");
  }
}

/// The term data's kinematics brought to the configuration in x.
KinematicsCache& kinematicsAt(const FrameInState& ee, ConstVectorRef x, TermData& data) {
  RobotWorkspace& workspace = *static_cast<RobotTermData&>(data).workspace;
  return workspace.kinematicsAt(x.segment(ee.q_offset, ee.model->model().nq));
}

std::unique_ptr<TermData> kinematicTermData(const FrameInState& ee, SharedData* shared) {
  return std::make_unique<RobotTermData>(WorkspaceLink(shared, ee.model));
}

using RotationJacobian = Eigen::Matrix<double, 9, Eigen::Dynamic, 0, 9, kMaxConfigurationDim>;

/// G with column k = vec(dR/dq_k) = vec([omega_k]x R), omega_k the angular Jacobian column k.
template <typename Jacobian>
void rotationJacobian(const Jacobian& J, const Eigen::Matrix3d& R, int nq, RotationJacobian& G) {
  G.resize(9, nq);
  for (int k = 0; k < nq; ++k) {
    const Eigen::Vector3d omega = J.template block<3, 1>(3, k);
    const Eigen::Matrix3d dR = skew(omega) * R;
    G.col(k) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(dR.data());
  }
}

}  // namespace

EndEffectorPositionCost::EndEffectorPositionCost(FrameInState ee, int x_d_offset,
                                                 Eigen::Vector3d weights, int engaged_offset,
                                                 Eigen::Vector3d target_weights)
    : ee_(std::move(ee)),
      x_d_offset_(x_d_offset),
      weights_(weights),
      engaged_offset_(engaged_offset),
      target_weights_(target_weights) {
  requireFrame(ee_, "EndEffectorPositionCost");
}

Eigen::Vector3d EndEffectorPositionCost::weightsAt(ConstVectorRef x) const {
  if (engaged_offset_ < 0) return weights_;
  const double engaged = x(engaged_offset_);
  if (engaged == 0.0) return weights_;  // a position-only operator: exactly the task's weights
  return weights_ + engaged * (target_weights_ - weights_);
}

std::unique_ptr<TermData> EndEffectorPositionCost::createData(SharedData* shared) const {
  return kinematicTermData(ee_, shared);
}

Eigen::Vector3d EndEffectorPositionCost::error(ConstVectorRef x, TermData& data) const {
  KinematicsCache& cache = kinematicsAt(ee_, x, data);
  return cache.placement(ee_.frame).translation - x.segment<3>(x_d_offset_);
}

double EndEffectorPositionCost::value(double, ConstVectorRef x, ConstVectorRef,
                                      TermData& data) const {
  const Eigen::Vector3d e = error(x, data);
  return 0.5 * e.dot(weightsAt(x).cwiseProduct(e));
}

void EndEffectorPositionCost::addQuadraticApproximation(double, ConstVectorRef x, ConstVectorRef,
                                                        double scale, TermData& data,
                                                        QuadraticModel& model) const {
  KinematicsCache& cache = kinematicsAt(ee_, x, data);
  const Eigen::Vector3d e = cache.placement(ee_.frame).translation - x.segment<3>(x_d_offset_);
  const Eigen::Vector3d weights = weightsAt(x);
  const Eigen::Vector3d Qe = weights.cwiseProduct(e);
  const int nq = ee_.model->model().nq;
  const int qo = ee_.q_offset;
  const int xo = x_d_offset_;
  const auto J = cache.jacobian(ee_.frame).topRows<3>();
  model.value += scale * 0.5 * e.dot(Qe);
  model.dx.segment(qo, nq).noalias() += scale * (J.transpose() * Qe);
  model.dx.segment<3>(xo) -= scale * Qe;
  const Eigen::Matrix3d Q = (scale * weights).asDiagonal();
  const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxConfigurationDim> QJ = Q * J;
  model.dxx.block(qo, qo, nq, nq).noalias() += J.transpose() * QJ;
  model.dxx.block(qo, xo, nq, 3) -= QJ.transpose();
  model.dxx.block(xo, qo, 3, nq) -= QJ;
  model.dxx.block<3, 3>(xo, xo) += Q;
}

EndEffectorOrientationCost::EndEffectorOrientationCost(FrameInState ee,
                                                       Eigen::Matrix3d rotation_ref, double weight)
    : ee_(std::move(ee)), rotation_ref_(rotation_ref), weight_(weight) {
  requireFrame(ee_, "EndEffectorOrientationCost");
}

std::unique_ptr<TermData> EndEffectorOrientationCost::createData(SharedData* shared) const {
  return kinematicTermData(ee_, shared);
}

double EndEffectorOrientationCost::value(double, ConstVectorRef x, ConstVectorRef,
                                         TermData& data) const {
  KinematicsCache& cache = kinematicsAt(ee_, x, data);
  return 0.5 * weight_ * (cache.placement(ee_.frame).rotation - rotation_ref_).squaredNorm();
}

void EndEffectorOrientationCost::addQuadraticApproximation(double, ConstVectorRef x, ConstVectorRef,
                                                           double scale, TermData& data,
                                                           QuadraticModel& model) const {
  KinematicsCache& cache = kinematicsAt(ee_, x, data);
  const Eigen::Matrix3d& R = cache.placement(ee_.frame).rotation;
  const Eigen::Matrix3d E = R - rotation_ref_;
  const int nq = ee_.model->model().nq;
  const int qo = ee_.q_offset;
  const auto& J = cache.jacobian(ee_.frame);
  RotationJacobian G;
  rotationJacobian(J, R, nq, G);
  const Eigen::Map<const Eigen::Matrix<double, 9, 1>> e(E.data());
  const double w = scale * weight_;
  model.value += 0.5 * w * e.squaredNorm();
  model.dx.segment(qo, nq).noalias() += w * (G.transpose() * e);
  model.dxx.block(qo, qo, nq, nq).noalias() += w * (G.transpose() * G);
}

EndEffectorOrientationTargetCost::EndEffectorOrientationTargetCost(FrameInState ee,
                                                                   Eigen::Matrix3d rotation_ref,
                                                                   int theta_offset, double weight,
                                                                   int engaged_offset,
                                                                   double target_weight)
    : ee_(std::move(ee)),
      rotation_ref_(rotation_ref),
      theta_offset_(theta_offset),
      weight_(weight),
      engaged_offset_(engaged_offset),
      target_weight_(target_weight) {
  requireFrame(ee_, "EndEffectorOrientationTargetCost");
  if (theta_offset_ < 0) {
    throw std::invalid_argument(
        "teleop: EndEffectorOrientationTargetCost: theta_offset must be >= 0 (got " +
        std::to_string(theta_offset_) + ")");
  }
}

double EndEffectorOrientationTargetCost::weightAt(ConstVectorRef x) const {
  if (engaged_offset_ < 0) return weight_;
  return weight_ + x(engaged_offset_) * (target_weight_ - weight_);
}

Eigen::Matrix3d EndEffectorOrientationTargetCost::targetRotation(ConstVectorRef x) const {
  return so3Exp(x.segment<3>(theta_offset_)) * rotation_ref_;
}

std::unique_ptr<TermData> EndEffectorOrientationTargetCost::createData(SharedData* shared) const {
  return kinematicTermData(ee_, shared);
}

double EndEffectorOrientationTargetCost::value(double, ConstVectorRef x, ConstVectorRef,
                                               TermData& data) const {
  KinematicsCache& cache = kinematicsAt(ee_, x, data);
  return 0.5 * weightAt(x) *
         (cache.placement(ee_.frame).rotation - targetRotation(x)).squaredNorm();
}

void EndEffectorOrientationTargetCost::addQuadraticApproximation(double, ConstVectorRef x,
                                                                 ConstVectorRef, double scale,
                                                                 TermData& data,
                                                                 QuadraticModel& model) const {
  KinematicsCache& cache = kinematicsAt(ee_, x, data);
  const Eigen::Matrix3d& R = cache.placement(ee_.frame).rotation;
  const Eigen::Vector3d theta = x.segment<3>(theta_offset_);
  const Eigen::Matrix3d R_d = so3Exp(theta) * rotation_ref_;
  const Eigen::Matrix3d E = R - R_d;
  const int nq = ee_.model->model().nq;
  const int qo = ee_.q_offset;
  const int to = theta_offset_;
  const auto& J = cache.jacobian(ee_.frame);
  RotationJacobian G;
  rotationJacobian(J, R, nq, G);
  // d(-R_d)/dtheta_k = -[J_l(theta) e_k]x R_d.
  const Eigen::Matrix3d J_l = so3LeftJacobian(theta);
  Eigen::Matrix<double, 9, 3> G_theta;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d dR = -skew(Eigen::Vector3d(J_l.col(k))) * R_d;
    G_theta.col(k) = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(dR.data());
  }
  const Eigen::Map<const Eigen::Matrix<double, 9, 1>> e(E.data());
  const double w = scale * weightAt(x);
  model.value += 0.5 * w * e.squaredNorm();
  model.dx.segment(qo, nq).noalias() += w * (G.transpose() * e);
  model.dx.segment<3>(to).noalias() += w * (G_theta.transpose() * e);
  model.dxx.block(qo, qo, nq, nq).noalias() += w * (G.transpose() * G);
  const Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxConfigurationDim, 3> cross =
      w * (G.transpose() * G_theta);
  model.dxx.block(qo, to, nq, 3) += cross;
  model.dxx.block(to, qo, 3, nq) += cross.transpose();
  model.dxx.block<3, 3>(to, to).noalias() += w * (G_theta.transpose() * G_theta);
}

}  // namespace tether
