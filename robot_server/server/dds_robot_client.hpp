#pragma once
// The robot over DDS, as the robot server drives it: reads tether_RobotState on
// "tether/<robot>/state" (validated, newest kept) and writes tether_JointCommand on
// "tether/<robot>/command", the streams sim_robot --dds and a hardware driver serve. States are
// judged on arrival (joint count, content, and only the bound robot interface's writer: see
// protocol/arrival_filter.hpp), so a rejected state never displaces the newest valid one.

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>

#include "common/clock.hpp"
#include "common/log.hpp"
#include "protocol/arrival_filter.hpp"
#include "protocol/dds.hpp"
#include "protocol/robot_interface.hpp"
#include "protocol/validation.hpp"

namespace tether {

class DdsRobotClient final : public RobotInterface {
 public:
  /// The participant is shared by the whole process (one secure identity per process) and must
  /// outlive the client. num_joints (1 .. tether_MAX_JOINTS): a state for another joint count is
  /// rejected. With `events`, the state reader's deadline, liveliness and match statuses go there.
  DdsRobotClient(Participant& participant, const std::string& robot, int num_joints,
                 const Clock& clock, const RobotStateLimits& limits = {},
                 const FreshnessLimits& freshness = {}, EventQueue* events = nullptr);

  /// Takes the pending states (here, on the caller's thread), validates each and copies the newest
  /// accepted one so far into out. Allocates nothing.
  bool latestState(tether_RobotState& out) override;
  /// Writes the command with seq (+1 per command) and stamp_ns (the Clock now) set. A command for
  /// another joint count is dropped and counted. Allocates nothing.
  void sendCommand(const tether_JointCommand& command) override;
  /// "DDS tether/<robot>/{state,command} on domain <d>".
  std::string describe() const override;

  /// Time since the newest accepted state was taken (Clock of the client); the largest TimeNs
  /// before the first. Takes happen in latestState(): call it at the control rate.
  TimeNs newestStateAge() const;
  static constexpr TimeNs kNoState = std::numeric_limits<TimeNs>::max();

  // ---- counters (readable from any thread) ----
  std::uint64_t statesAccepted() const { return accepted_.load(std::memory_order_relaxed); }
  /// Every rejected state: on arrival (wrong joint count, content, another writer) plus the
  /// validator's freshness and sequence reasons.
  std::uint64_t statesRejected() const {
    return filter_.rejects().total() + rejected_.load(std::memory_order_relaxed);
  }
  std::uint64_t wrongJointCount() const { return filter_.rejects().wrongJointCount(); }
  /// States refused because they came from a writer other than the bound one.
  std::uint64_t foreignStates() const { return filter_.rejects().foreign(); }
  /// The state writer the client is bound to (see WriterBinding); its participant once
  /// latestState() has named it.
  const WriterBinding& stateBinding() const { return binding_; }
  std::uint64_t commandsSent() const { return commands_sent_.load(std::memory_order_relaxed); }
  /// Commands not sent: wrong joint count, or refused by Cyclone.
  std::uint64_t commandsDropped() const {
    return commands_dropped_.load(std::memory_order_relaxed);
  }
  /// The counts by reason, on arrival and in the validator (read on the latestState() thread).
  RejectCounts rejects() const;

  std::uint32_t stateWritersMatched() const { return reader_.matchedWriters(); }
  std::uint32_t commandReadersMatched() const { return writer_.matchedReaders(); }
  const std::string& stateTopic() const { return state_topic_.name(); }
  const std::string& commandTopic() const { return command_topic_.name(); }
  int numJoints() const { return num_joints_; }

 private:
  const Clock& clock_;
  int num_joints_;
  dds_domainid_t domain_;
  Topic<tether_RobotState> state_topic_;
  Topic<tether_JointCommand> command_topic_;
  WriterBinding binding_;
  ArrivalFilter<tether_RobotState, RobotStateLimits> filter_;
  Reader<tether_RobotState> reader_;
  Writer<tether_JointCommand> writer_;
  RobotStateValidator validator_;
  std::string log_name_;  // "robot_server: <state topic>"
  tether_RobotState newest_{};
  bool have_state_ = false;
  dds_instance_handle_t taken_from_ = 0;  // the writer of the last state taken
  tether_JointCommand outgoing_{};
  std::uint64_t command_seq_ = 0;
  LogThrottle wrong_command_log_{kNsPerSecond};

  std::atomic<TimeNs> newest_taken_{0};
  std::atomic<bool> any_state_{false};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> rejected_{0};  // by the validator
  std::atomic<std::uint64_t> commands_sent_{0};
  std::atomic<std::uint64_t> commands_dropped_{0};
};

}  // namespace tether
