#include "sim_robot/dds_robot_interface.hpp"

#include <cstring>
#include <stdexcept>

#include "protocol/robot_interface.hpp"
#include "protocol/state_codec.hpp"
#include "sim_robot/robot_state_conversion.hpp"

namespace tether {

DdsRobotInterface::DdsRobotInterface(int domain, const std::string& robot, int num_joints,
                                     const Clock& clock, const SecurityOptions& security)
    : clock_(clock),
      num_joints_(num_joints),
      participant_(static_cast<dds_domainid_t>(domain), security),
      state_topic_(participant_, robot),
      command_topic_(participant_, robot),
      joints_topic_(participant_, robot),
      writer_(participant_, state_topic_),
      filter_(JointCommandLimits{}, static_cast<std::uint32_t>(num_joints), &binding_),
      reader_(participant_, command_topic_, filter_),
      validator_(command_topic_.name()),
      log_name_("sim_robot: " + command_topic_.name()) {
  if (num_joints < 1 || num_joints > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument(
        "sim_robot: " + std::to_string(num_joints) +
        " joints do not fit the wire's MAX_JOINTS = " + std::to_string(tether_MAX_JOINTS));
  }
  command_.setJoints(num_joints);
}

namespace {

void copyName(const std::string& name, char (&out)[64], const std::string& what) {
  if (name.size() >= sizeof(out)) {
    throw std::invalid_argument("sim_robot: " + what + " '" + name +
                                "' is longer than the wire's 63 bytes");
  }
  std::memset(out, 0, sizeof(out));
  std::memcpy(out, name.data(), name.size());
}

}  // namespace

DdsRobotInterface::DdsRobotInterface(int domain, const std::string& robot,
                                     const std::vector<std::string>& joint_names,
                                     const std::string& model_name, const Clock& clock,
                                     const SecurityOptions& security)
    : DdsRobotInterface(domain, robot, static_cast<int>(joint_names.size()), clock, security) {
  tether_RobotJoints joints{};
  copyName(model_name, joints.robot, "robot name");
  joints.num_joints = static_cast<std::uint32_t>(joint_names.size());
  for (std::size_t j = 0; j < joint_names.size(); ++j) {
    copyName(joint_names[j], joints.names[j], "joint name");
  }
  joints_writer_ = std::make_unique<Writer<tether_RobotJoints>>(participant_, joints_topic_);
  if (!joints_writer_->write(joints)) {
    throw std::runtime_error("sim_robot: cannot write " + joints_topic_.name());
  }
}

void DdsRobotInterface::publish(const SimState& state) {
  toRobotStateSample(state, ++seq_, clock_.now(), num_joints_, state_);
  encode(state_, state_msg_);
  writer_.write(state_msg_);
}

bool DdsRobotInterface::poll(TimeNs max_age) {
  const TimeNs now = clock_.now();
  reader_.takeEach([&](const tether_JointCommand& sample, const dds_sample_info_t& info) {
    // A new robot server (the bound one was lost) numbers its commands afresh.
    if (info.publication_handle != taken_from_) {
      if (taken_from_ != 0) validator_.restartSequence();
      taken_from_ = info.publication_handle;
    }
    // The content was checked on arrival (filter_): freshness and sequence remain.
    if (validator_.checkJudged(sample.seq, sample.stamp_ns, now, std::nullopt)) return;
    decodeChecked(sample, command_);
    have_command_ = true;
    command_received_ = now;
  });
  filter_.rejects().report(log_name_, now);
  binding_.report(reader_.handle(), log_name_);
  return have_command_ && now - command_received_ <= max_age;
}

void DdsRobotInterface::commandTorque(const SimState& state, Eigen::VectorXd& tau) const {
  tether::commandTorque(command_, state.joint_position, state.joint_velocity, tau);
}

}  // namespace tether
