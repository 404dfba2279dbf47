#include "sim_robot/dds_robot_interface.hpp"

#include <stdexcept>

#include <Eigen/Geometry>

namespace tether {

DdsRobotInterface::DdsRobotInterface(int domain, const std::string& robot, int num_joints,
                                     const Clock& clock)
    : clock_(clock),
      num_joints_(num_joints),
      participant_(static_cast<dds_domainid_t>(domain)),
      state_topic_(participant_, robot),
      command_topic_(participant_, robot),
      writer_(participant_, state_topic_),
      reader_(participant_, command_topic_),
      validator_(command_topic_.name()) {
  if (num_joints < 1 || num_joints > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument(
        "sim_robot: " + std::to_string(num_joints) +
        " joints do not fit the wire's MAX_JOINTS = " + std::to_string(tether_MAX_JOINTS));
  }
}

void DdsRobotInterface::publish(const SimState& state) {
  tether_RobotState& m = state_msg_;
  m.seq = ++seq_;
  m.stamp_ns = clock_.now();
  m.num_joints = static_cast<std::uint32_t>(num_joints_);
  for (int j = 0; j < num_joints_; ++j) {
    m.q[j] = state.joint_position(j);
    m.dq[j] = state.joint_velocity(j);
    m.tau[j] = state.joint_torque(j);
  }
  const Eigen::Quaterniond orientation(state.base_pose_world.rotation);
  for (int i = 0; i < 3; ++i) {
    m.base_pose_world.position[i] = state.base_pose_world.translation(i);
    m.base_twist_world[i] = state.base_linear_velocity_world(i);
    m.base_twist_world[3 + i] = state.base_angular_velocity_world(i);
  }
  m.base_pose_world.orientation[0] = orientation.w();
  m.base_pose_world.orientation[1] = orientation.x();
  m.base_pose_world.orientation[2] = orientation.y();
  m.base_pose_world.orientation[3] = orientation.z();
  for (std::size_t k = 0; k < tether_MAX_CONTACTS; ++k) {
    m.contact[k] = k < state.feet.size() && state.feet[k].in_contact;
  }
  const Eigen::Matrix3d& R = state.ft_sensor_pose_world.rotation;
  const Eigen::Vector3d force = R * state.ft_wrench_sensor.head<3>();
  const Eigen::Vector3d torque = R * state.ft_wrench_sensor.tail<3>();
  for (int i = 0; i < 3; ++i) {
    m.ft_force_world[i] = force(i);
    m.ft_torque_world[i] = torque(i);
  }
  writer_.write(m);
}

bool DdsRobotInterface::poll(TimeNs max_age) {
  const TimeNs now = clock_.now();
  reader_.takeEach([&](const tether_JointCommand& sample, const dds_sample_info_t&) {
    if (static_cast<int>(sample.num_joints) != num_joints_) {
      ++wrong_joint_count_;
      if (wrong_count_log_.allow(now)) {
        spdlog::warn("sim_robot: {}: command for {} joints, the robot has {} (dropped; {} more)",
                     command_topic_.name(), sample.num_joints, num_joints_,
                     wrong_count_log_.suppressed());
      }
      return;
    }
    if (!validator_.accept(sample, now)) return;
    command_ = sample;
    have_command_ = true;
    command_received_ = now;
  });
  return have_command_ && now - command_received_ <= max_age;
}

void DdsRobotInterface::commandTorque(const SimState& state, Eigen::VectorXd& tau) const {
  for (int j = 0; j < num_joints_; ++j) {
    tau(j) = command_.tau_ff[j] + command_.kp[j] * (command_.q_ref[j] - state.joint_position(j)) +
             command_.kd[j] * (command_.dq_ref[j] - state.joint_velocity(j));
  }
}

}  // namespace tether
