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
      filter_(limits, static_cast<std::uint32_t>(num_joints), &binding_),
      reader_(participant, state_topic_, filter_, events),
      writer_(participant, command_topic_),
      validator_(state_topic_.name(), limits, freshness),
      log_name_("robot_server: " + state_topic_.name()) {
  if (num_joints < 1 || num_joints > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument(
        "robot_server: robot " + robot + ": " + std::to_string(num_joints) +
        " joints do not fit the wire's 1 .. MAX_JOINTS = " + std::to_string(tether_MAX_JOINTS));
  }
}

bool DdsRobotClient::latestState(tether_RobotState& out) {
  const TimeNs now = clock_.now();
  reader_.takeEach([&](const tether_RobotState& sample, const dds_sample_info_t& info) {
    // A new robot interface (the bound one was lost) numbers its states afresh.
    if (info.publication_handle != taken_from_) {
      if (taken_from_ != 0) validator_.restartSequence();
      taken_from_ = info.publication_handle;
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
  filter_.rejects().report(log_name_, now);
  binding_.report(reader_.handle(), log_name_);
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

RejectCounts DdsRobotClient::rejects() const {
  RejectCounts c = filter_.rejects().counts();
  for (std::size_t i = 0; i < kRejectReasonCount; ++i) c.count[i] += validator_.rejects().count[i];
  return c;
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
