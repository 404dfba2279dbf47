#include "robot_server/server/state_estimate.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "protocol/state_codec.hpp"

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
  if (!robot.latestState(sample_)) return StateStatus::kSilent;
  new_sample_ = sample_.seq != last_seq_ || !have_state_;
  if (new_sample_) {
    last_seq_ = sample_.seq;
    last_time_ = now;
  } else if (now - last_time_ > timeout_) {
    return StateStatus::kSilent;
  }
  return decode();
}

StateStatus StateEstimator::decode() {
  if (sample_.numJoints() != nj_) {
    fault_ = "robot reports " + std::to_string(sample_.numJoints()) + " joints, the model has " +
             std::to_string(nj_);
    return StateStatus::kFault;
  }
  modelConfiguration(sample_, model_.num_base_dofs, state_.q);
  if (floating_) {
    // The yaw continues from the previous state's across +-pi (the MPC's state is continuous).
    if (have_state_) state_.q(3) = unwrapYaw(state_.q(3), last_yaw_);
    last_yaw_ = state_.q(3);
  }
  modelVelocity(sample_, model_.num_base_dofs, state_.q, state_.v);
  have_state_ = true;
  if (!state_.q.allFinite() || !state_.v.allFinite()) {
    fault_ = "non-finite robot state";
    return StateStatus::kFault;
  }
  updateKinematics();
  return StateStatus::kFresh;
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
  s.ee_rotation = data_.frame_placement[ee_frame_].rotation;
  for (std::size_t k = 0; k < foot_frames_.size(); ++k) {
    s.feet.col(static_cast<Eigen::Index>(k)) = data_.frame_placement[foot_frames_[k]].translation;
  }
  s.base.origin = floating_ ? Eigen::Vector3d(s.q.head<3>()) : Eigen::Vector3d::Zero();
  s.base.yaw = floating_ ? s.q(3) : 0.0;
  // The contact wrench at the sensor, F_w, without the tool's weight (none without a sensor).
  if (ft_frame_ < 0) {
    s.contact_force.setZero();
    s.contact_torque.setZero();
    s.contact_torque_tool.setZero();
    return;
  }
  s.contact_force = sample_.ft_force;
  s.contact_torque = sample_.ft_torque;
  const Transform& sensor = data_.frame_placement[ft_frame_];
  tool_.compensate(sensor.rotation, m.gravity_world, s.contact_force, s.contact_torque);
  if (tool_inertia_ && tool_.mass > 0.0) removeToolInertia();
  s.contact_torque_tool =
      s.contact_torque - (s.ee_position - sensor.translation).cross(s.contact_force);
}

void StateEstimator::compensateToolInertia(bool on, double cutoff_hz) {
  tool_inertia_ = on;
  tool_cutoff_hz_ = cutoff_hz;
  have_tool_velocity_ = false;
  tool_acceleration_.setZero();
}

void StateEstimator::removeToolInertia() {
  MeasuredState& s = state_;
  const Eigen::Vector3d r = data_.frame_placement[ft_frame_].rotation * tool_.com_sensor;
  const RobotData::Matrix6X& J = frameJacobian(model_, data_, ft_frame_);
  const Eigen::Vector3d v_com = J.topRows<3>() * s.v + (J.bottomRows<3>() * s.v).cross(r);
  if (new_sample_) {
    previous_sample_time_ = sample_time_;
    sample_time_ = last_time_;
    const double dt = nsToSeconds(sample_time_ - previous_sample_time_);
    if (have_tool_velocity_ && dt > 0.0) {
      const double alpha = 1.0 - std::exp(-2.0 * M_PI * tool_cutoff_hz_ * dt);
      tool_acceleration_ += alpha * ((v_com - tool_velocity_) / dt - tool_acceleration_);
    }
    tool_velocity_ = v_com;
    have_tool_velocity_ = true;
  }
  // The sensor carries the tool's weight and its acceleration: F = m g - m a + F_contact.
  const Eigen::Vector3d inertial = tool_.mass * tool_acceleration_;
  s.contact_force += inertial;
  s.contact_torque += r.cross(inertial);
}

}  // namespace tether
