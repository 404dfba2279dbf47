#include "robot_server/server/state_estimate.hpp"

#include <Eigen/Geometry>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/rotations.hpp"

namespace tether {

StateEstimator::StateEstimator(const RobotModel& model, int ee_frame, std::vector<int> foot_frames,
                               int ft_frame, ToolLoad tool, TimeNs timeout)
    : model_(model),
      floating_(model.num_base_dofs > 0),
      nj_(model.nv - model.num_base_dofs),
      ee_frame_(ee_frame),
      foot_frames_(std::move(foot_frames)),
      ft_frame_(ft_frame),
      tool_(tool),
      timeout_(timeout),
      data_(model) {
  state_.q.setZero(model.nq);
  state_.v.setZero(model.nv);
  state_.x.setZero(floating_ ? 6 + model.nq : model.nq);
  state_.feet.setZero(3, static_cast<Eigen::Index>(foot_frames_.size()));
}

StateEstimator::StateEstimator(const RobotSetup& robot, TimeNs timeout)
    : StateEstimator(robot.model(), robot.eeFrame(), robot.footFrames(), robot.ftFrame(),
                     robot.toolLoad(), timeout) {}

StateStatus StateEstimator::update(RobotInterface& robot, TimeNs now) {
  if (!robot.latestState(msg_)) return StateStatus::kSilent;
  if (msg_.seq != last_seq_ || !have_state_) {
    last_seq_ = msg_.seq;
    last_time_ = now;
  } else if (now - last_time_ > timeout_) {
    return StateStatus::kSilent;
  }
  return decode();
}

StateStatus StateEstimator::decode() {
  if (static_cast<int>(msg_.num_joints) != nj_) {
    fault_ = "robot reports " + std::to_string(msg_.num_joints) + " joints, the model has " +
             std::to_string(nj_);
    return StateStatus::kFault;
  }
  if (floating_) decodeBase(msg_);
  const int nb = model_.num_base_dofs;
  for (int j = 0; j < nj_; ++j) {
    state_.q(nb + j) = msg_.q[j];
    state_.v(nb + j) = msg_.dq[j];
  }
  have_state_ = true;
  if (!state_.q.allFinite() || !state_.v.allFinite()) {
    fault_ = "non-finite robot state";
    return StateStatus::kFault;
  }
  updateKinematics();
  return StateStatus::kFresh;
}

void StateEstimator::decodeBase(const tether_RobotState& msg) {
  const tether_Pose& pose = msg.base_pose_world;
  const Eigen::Quaterniond orientation(pose.orientation[0], pose.orientation[1],
                                       pose.orientation[2], pose.orientation[3]);
  const Eigen::Matrix3d R = orientation.normalized().toRotationMatrix();
  Eigen::Vector3d euler = rotationToEulerZyx<double>(R);
  euler(0) = have_state_ ? last_yaw_ + wrapAngle(euler(0) - last_yaw_) : euler(0);
  last_yaw_ = euler(0);
  state_.q.head<3>() = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  state_.q.segment<3>(3) = euler;
  state_.v.head<3>() = Eigen::Map<const Eigen::Vector3d>(msg.base_twist_world);
  state_.v.segment<3>(3) = angularVelocityWorldToEulerZyxRates<double>(euler) *
                           Eigen::Map<const Eigen::Vector3d>(msg.base_twist_world + 3);
}

void StateEstimator::updateKinematics() {
  const RobotModel& m = model_;
  MeasuredState& s = state_;
  if (floating_) {
    ccrba(m, data_, s.q, s.v);
    s.x.head<6>() = data_.centroidal_momentum;
    s.x.tail(m.nq) = s.q;
  } else {
    forwardKinematics(m, data_, s.q);
    s.x = s.q;
  }
  updateFramePlacements(m, data_);
  s.ee_position = data_.frame_placement[ee_frame_].translation;
  for (std::size_t k = 0; k < foot_frames_.size(); ++k) {
    s.feet.col(static_cast<Eigen::Index>(k)) = data_.frame_placement[foot_frames_[k]].translation;
  }
  s.base.origin = floating_ ? Eigen::Vector3d(s.q.head<3>()) : Eigen::Vector3d::Zero();
  s.base.yaw = floating_ ? s.q(3) : 0.0;
  // The contact wrench at the sensor, F_w, without the tool's weight (none without a sensor).
  if (ft_frame_ < 0) {
    s.contact_force.setZero();
    s.contact_torque.setZero();
    return;
  }
  s.contact_force = Eigen::Map<const Eigen::Vector3d>(msg_.ft_force_world);
  s.contact_torque = Eigen::Map<const Eigen::Vector3d>(msg_.ft_torque_world);
  tool_.compensate(data_.frame_placement[ft_frame_].rotation, m.gravity_world, s.contact_force,
                   s.contact_torque);
}

}  // namespace tether
