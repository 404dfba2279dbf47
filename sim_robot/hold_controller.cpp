#include "sim_robot/hold_controller.hpp"

#include <algorithm>
#include <stdexcept>

#include <Eigen/LU>

#include <Eigen/Cholesky>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/rotations.hpp"
#include "protocol/state_codec.hpp"

namespace tether {

HoldController::HoldController(const RobotModel& model, const std::vector<std::string>& joint_names,
                               const Eigen::VectorXd& effort,
                               const std::vector<std::string>& foot_frames,
                               const HoldSettings& gains, double time_step)
    : model_(model), data_(model) {
  const int n = static_cast<int>(joint_names.size());
  if (effort.size() != n) throw std::invalid_argument("HoldController: one effort per joint");
  for (const std::string& name : joint_names) {
    int index = -1;
    for (std::size_t k = 0; k < model.joint_names.size(); ++k) {
      if (model.joint_names[k] == name) index = model.num_base_dofs + static_cast<int>(k);
    }
    if (index < 0) {
      throw std::invalid_argument("HoldController: the model of " + model.source_path +
                                  " has no joint " + name);
    }
    model_index_.push_back(index);
  }
  if (model.nq - model.num_base_dofs != n) {
    throw std::invalid_argument("HoldController: the model has " +
                                std::to_string(model.nq - model.num_base_dofs) +
                                " joints, the simulator " + std::to_string(n));
  }
  if (model.base_type == BaseType::kFloating) {
    for (const std::string& foot : foot_frames) foot_frames_.push_back(model.frameIndex(foot));
    if (foot_frames_.size() < 3) {
      throw std::invalid_argument("HoldController: a floating base needs >= 3 feet to stand on");
    }
  }
  if (!(time_step > 0.0)) throw std::invalid_argument("HoldController: time_step must be > 0");
  nominal_.resize(n);
  for (int j = 0; j < n; ++j) nominal_(j) = model.nominal_configuration(model_index_[j]);
  const Eigen::MatrixXd inverse_mass = crba(model, data_, model.nominal_configuration).inverse();
  kp_.resize(n);
  kd_.resize(n);
  for (int j = 0; j < n; ++j) {
    const double inertia = 1.0 / inverse_mass(model_index_[j], model_index_[j]);
    kp_(j) = std::min(gains.kp_per_effort * effort(j), 0.5 * inertia / (time_step * time_step));
    kd_(j) = std::min(gains.kd_per_effort * effort(j), 0.5 * inertia / time_step);
  }
  reference_ = nominal_;
  q_ = Eigen::VectorXd::Zero(model.nq);
  const int rows = 3 * static_cast<int>(foot_frames_.size());
  contact_base_jacobian_.setZero(rows, 6);
  contact_jacobian_.setZero(rows, model.nv);
  foot_forces_.setZero(rows);
  generalized_.setZero(model.nv);
  gravity_.setZero(n);
  torque_.setZero(n);
}

Transform HoldController::nominalBasePose() const {
  Transform pose;
  if (model_.base_type != BaseType::kFloating) return pose;
  pose.translation = model_.nominal_configuration.head<3>();
  pose.rotation =
      eulerZyxToRotation<double>(Eigen::Vector3d(model_.nominal_configuration.segment<3>(3)));
  return pose;
}

void HoldController::toModelConfiguration(const SimState& state, Eigen::VectorXd& q) const {
  q.setZero(model_.nq);
  if (model_.base_type == BaseType::kFloating) {
    q.head<6>() =
        floatingBaseCoordinates(state.base_pose_world.translation, state.base_pose_world.rotation);
  }
  for (std::size_t j = 0; j < model_index_.size(); ++j) {
    q(model_index_[j]) = state.joint_position(static_cast<Eigen::Index>(j));
  }
}

const Eigen::VectorXd& HoldController::gravityCompensation(const SimState& state) {
  toModelConfiguration(state, q_);
  generalized_ = computeGeneralizedGravity(model_, data_, q_);
  if (!foot_frames_.empty()) {
    // computeGeneralizedGravity ran the forward kinematics at q_.
    updateFramePlacements(model_, data_);
    for (std::size_t k = 0; k < foot_frames_.size(); ++k) {
      const auto& J = frameJacobian(model_, data_, foot_frames_[k]);
      contact_jacobian_.middleRows<3>(3 * static_cast<Eigen::Index>(k)) = J.topRows<3>();
    }
    contact_base_jacobian_ = contact_jacobian_.leftCols<6>();
    // Minimum-norm f with J_b^T f = g_b: f = J_b (J_b^T J_b)^-1 g_b.
    const Eigen::Matrix<double, 6, 6> gram =
        contact_base_jacobian_.transpose() * contact_base_jacobian_;
    const Eigen::Matrix<double, 6, 1> y = gram.llt().solve(generalized_.head<6>());
    foot_forces_.noalias() = contact_base_jacobian_ * y;
    generalized_.noalias() -= contact_jacobian_.transpose() * foot_forces_;
  }
  for (std::size_t j = 0; j < model_index_.size(); ++j) {
    gravity_(static_cast<Eigen::Index>(j)) = generalized_(model_index_[j]);
  }
  return gravity_;
}

const Eigen::VectorXd& HoldController::torque(const SimState& state) {
  gravityCompensation(state);
  torque_ = gravity_;
  torque_.array() += kp_.array() * (reference_ - state.joint_position).array() -
                     kd_.array() * state.joint_velocity.array();
  return torque_;
}

}  // namespace tether
