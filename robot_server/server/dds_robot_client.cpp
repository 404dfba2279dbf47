#include "robot_server/server/dds_robot_client.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include <spdlog/spdlog.h>

#include "protocol/state_codec.hpp"

namespace tether {

DdsRobotClient::DdsRobotClient(Participant& participant, const std::string& robot, int num_joints,
                               const Clock& clock, const RobotStateLimits& limits,
                               const FreshnessLimits& freshness, EventQueue* events,
                               std::vector<std::string> joint_names)
    : clock_(clock),
      num_joints_(num_joints),
      domain_(participant.domain()),
      state_topic_(participant, robot),
      command_topic_(participant, robot),
      joints_topic_(participant, robot),
      filter_(limits, static_cast<std::uint32_t>(num_joints), &binding_),
      reader_(participant, state_topic_, filter_, events),
      writer_(participant, command_topic_),
      joints_reader_(participant, joints_topic_),
      validator_(state_topic_.name(), limits, freshness),
      log_name_("robot_server: " + state_topic_.name()),
      joint_names_(std::move(joint_names)) {
  if (num_joints < 1 || num_joints > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument(
        "robot_server: robot " + robot + ": " + std::to_string(num_joints) +
        " joints do not fit the wire's 1 .. MAX_JOINTS = " + std::to_string(tether_MAX_JOINTS));
  }
  if (!joint_names_.empty()) {
    if (static_cast<int>(joint_names_.size()) != num_joints) {
      throw std::invalid_argument("robot_server: robot " + robot + ": " +
                                  std::to_string(joint_names_.size()) + " joint names for " +
                                  std::to_string(num_joints) + " joints");
    }
    names_check_.store(JointNamesCheck::kAwaiting, std::memory_order_release);
  }
}

namespace {

/// A bounded string of the wire, up to its terminator (never past the array).
std::string_view wireString(const char (&text)[64]) {
  return std::string_view(text, strnlen(text, sizeof(text)));
}

std::string quotedList(const std::vector<std::string_view>& names) {
  std::string out;
  for (const std::string_view name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return "[" + out + "]";
}

}  // namespace

void DdsRobotClient::checkJointNames(const tether_RobotJoints& joints) {
  const std::size_t count = std::min<std::size_t>(joints.num_joints, tether_MAX_JOINTS);
  std::vector<std::string_view> theirs;
  for (std::size_t j = 0; j < count; ++j) theirs.push_back(wireString(joints.names[j]));
  std::vector<std::string_view> ours(joint_names_.begin(), joint_names_.end());
  const std::string robot(wireString(joints.robot));
  if (theirs == ours && joints.num_joints == joint_names_.size()) {
    if (names_check_.exchange(JointNamesCheck::kMatch) != JointNamesCheck::kMatch) {
      spdlog::info("robot_server: {}: the robot interface's {} joints ({}) are the model's",
                   joints_topic_.name(), count, robot);
    }
    return;
  }
  std::string difference;
  for (std::size_t j = 0; j < std::max(theirs.size(), ours.size()); ++j) {
    const std::string_view a = j < theirs.size() ? theirs[j] : "(none)";
    const std::string_view b = j < ours.size() ? ours[j] : "(none)";
    if (a != b) {
      difference =
          fmt::format("first difference at index {}: robot interface '{}', model '{}'", j, a, b);
      break;
    }
  }
  names_check_.store(JointNamesCheck::kMismatch, std::memory_order_release);
  spdlog::error(
      "robot_server: {}: the robot interface ({}) has {} joints {}, the model {} joints {}: {}; "
      "refusing its states (no command sent)",
      joints_topic_.name(), robot, joints.num_joints, quotedList(theirs), ours.size(),
      quotedList(ours), difference);
}

void DdsRobotClient::pollJointNames(TimeNs now) {
  joints_reader_.takeEach(
      [&](const tether_RobotJoints& sample, const dds_sample_info_t&) { checkJointNames(sample); });
  if (names_check_.load(std::memory_order_relaxed) == JointNamesCheck::kAwaiting &&
      first_state_ >= 0 && now - first_state_ > 2 * kNsPerSecond) {
    names_check_.store(JointNamesCheck::kNeverPublished, std::memory_order_release);
    spdlog::warn("robot_server: {}: driver publishes no joint names: only the count is checked",
                 joints_topic_.name());
  }
}

bool DdsRobotClient::latestState(RobotStateSample& out) {
  const TimeNs now = clock_.now();
  if (!joint_names_.empty()) pollJointNames(now);
  // Until the names are known to match (or 2 s have shown that none come), no state is taken.
  const JointNamesCheck check = names_check_.load(std::memory_order_relaxed);
  const bool refuse = check == JointNamesCheck::kMismatch || check == JointNamesCheck::kAwaiting;
  reader_.takeEach([&](const tether_RobotState& sample, const dds_sample_info_t& info) {
    if (first_state_ < 0) first_state_ = now;
    if (refuse) {
      refused_for_names_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    // A new robot interface (the bound one was lost) numbers its states afresh.
    if (info.publication_handle != taken_from_) {
      if (taken_from_ != 0) validator_.restartSequence();
      taken_from_ = info.publication_handle;
    }
    // The content was checked on arrival (filter_): freshness and sequence remain.
    if (validator_.checkJudged(sample.seq, sample.stamp_ns, now, std::nullopt)) {
      rejected_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    accepted_.fetch_add(1, std::memory_order_relaxed);
    decodeChecked(sample, newest_);
    have_state_ = true;
    newest_taken_.store(now, std::memory_order_relaxed);
    any_state_.store(true, std::memory_order_release);
  });
  filter_.rejects().report(log_name_, now);
  binding_.report(reader_.handle(), log_name_);
  if (refuse) {
    have_state_ = false;
    return false;
  }
  if (!have_state_) return false;
  out = newest_;
  return true;
}

void DdsRobotClient::sendCommand(const JointCommandSample& command) {
  const JointNamesCheck check = names_check_.load(std::memory_order_relaxed);
  if (check == JointNamesCheck::kMismatch || check == JointNamesCheck::kAwaiting) {
    commands_dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (command.numJoints() != num_joints_) {
    commands_dropped_.fetch_add(1, std::memory_order_relaxed);
    const TimeNs now = clock_.now();
    if (wrong_command_log_.allow(now)) {
      spdlog::warn("robot_server: {}: command for {} joints, the robot has {} (not sent; {} more)",
                   command_topic_.name(), command.numJoints(), num_joints_,
                   wrong_command_log_.suppressed());
    }
    return;
  }
  encode(command, outgoing_);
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
