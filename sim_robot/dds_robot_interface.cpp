#include "sim_robot/dds_robot_interface.hpp"

#include <stdexcept>

#include "protocol/robot_interface.hpp"
#include "sim_robot/robot_state_conversion.hpp"

namespace tether {

DdsRobotInterface::DdsRobotInterface(int domain, const std::string& robot, int num_joints,
                                     const Clock& clock, const SecurityOptions& security)
    : clock_(clock),
      num_joints_(num_joints),
      participant_(static_cast<dds_domainid_t>(domain), security),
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
  toRobotState(state, ++seq_, clock_.now(), num_joints_, state_msg_);
  writer_.write(state_msg_);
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
  tether::commandTorque(command_, state.joint_position, state.joint_velocity, tau);
}

}  // namespace tether
