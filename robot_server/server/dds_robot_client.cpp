#include "robot_server/server/dds_robot_client.hpp"

#include <stdexcept>

#include <spdlog/spdlog.h>

namespace tether {

DdsRobotClient::DdsRobotClient(Participant& participant, const std::string& robot, int num_joints,
                               const Clock& clock, const RobotStateLimits& limits,
                               const FreshnessLimits& freshness, EventQueue* events)
    : clock_(clock),
      num_joints_(num_joints),
      domain_(participant.domain()),
      state_topic_(participant, robot),
      command_topic_(participant, robot),
      reader_(participant, state_topic_, events),
      writer_(participant, command_topic_),
      validator_(state_topic_.name(), limits, freshness) {
  if (num_joints < 1 || num_joints > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument(
        "robot_server: robot " + robot + ": " + std::to_string(num_joints) +
        " joints do not fit the wire's 1 .. MAX_JOINTS = " + std::to_string(tether_MAX_JOINTS));
  }
}

bool DdsRobotClient::latestState(tether_RobotState& out) {
  const TimeNs now = clock_.now();
  reader_.takeEach([&](const tether_RobotState& sample, const dds_sample_info_t&) {
    if (static_cast<int>(sample.num_joints) != num_joints_) {
      wrong_joint_count_.fetch_add(1, std::memory_order_relaxed);
      rejected_.fetch_add(1, std::memory_order_relaxed);
      if (wrong_state_log_.allow(now)) {
        spdlog::warn("robot_server: {}: state for {} joints, the robot has {} (dropped; {} more)",
                     state_topic_.name(), sample.num_joints, num_joints_,
                     wrong_state_log_.suppressed());
      }
      return;
    }
    if (!validator_.accept(sample, now)) {
      rejected_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    accepted_.fetch_add(1, std::memory_order_relaxed);
    newest_ = sample;
    have_state_ = true;
    newest_taken_.store(now, std::memory_order_relaxed);
    any_state_.store(true, std::memory_order_release);
  });
  if (!have_state_) return false;
  out = newest_;
  return true;
}

void DdsRobotClient::sendCommand(const tether_JointCommand& command) {
  if (static_cast<int>(command.num_joints) != num_joints_) {
    commands_dropped_.fetch_add(1, std::memory_order_relaxed);
    const TimeNs now = clock_.now();
    if (wrong_command_log_.allow(now)) {
      spdlog::warn("robot_server: {}: command for {} joints, the robot has {} (not sent; {} more)",
                   command_topic_.name(), command.num_joints, num_joints_,
                   wrong_command_log_.suppressed());
    }
    return;
  }
  outgoing_ = command;
  outgoing_.seq = ++command_seq_;
  outgoing_.stamp_ns = clock_.now();
  if (writer_.write(outgoing_)) {
    commands_sent_.fetch_add(1, std::memory_order_relaxed);
  } else {
    commands_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
}

std::string DdsRobotClient::describe() const {
  const std::string& state = state_topic_.name();
  const std::string prefix = state.substr(0, state.rfind('/'));
  return "DDS " + prefix + "/{state,command} on domain " + std::to_string(domain_);
}

TimeNs DdsRobotClient::newestStateAge() const {
  if (!any_state_.load(std::memory_order_acquire)) return kNoState;
  return clock_.now() - newest_taken_.load(std::memory_order_relaxed);
}

}  // namespace tether
