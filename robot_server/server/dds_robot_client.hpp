#pragma once
// The robot over DDS, as the robot server drives it: reads tether_RobotState on
// "tether/<robot>/state" (validated, decoded, newest kept) and writes tether_JointCommand on
// "tether/<robot>/command" (encoded), the streams sim_robot --dds and a hardware driver serve.
// States are judged on arrival (joint count, content, and only the bound robot interface's writer:
// see protocol/arrival_filter.hpp), so a rejected state never displaces the newest valid one. Given
// the model's joint names, it checks them against the robot interface's
// ("tether/<robot>/joints"): until they match it takes no state and sends no command; on a
// mismatch it says so in an error line naming both; a robot interface that never publishes them
// is warned about once, 2 s after its first state, and from then only the count is checked.

#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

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
  /// joint_names: the model's actuated joints in the wire's order (empty: no names checked,
  /// else exactly num_joints of them).
  DdsRobotClient(Participant& participant, const std::string& robot, int num_joints,
                 const Clock& clock, const RobotStateLimits& limits = {},
                 const FreshnessLimits& freshness = {}, EventQueue* events = nullptr,
                 std::vector<std::string> joint_names = {});

  /// What the joints topic said of the robot interface's joints so far.
  enum class JointNamesCheck { kNotChecked, kAwaiting, kMatch, kMismatch, kNeverPublished };
  JointNamesCheck jointNamesCheck() const { return names_check_.load(std::memory_order_acquire); }
  /// States refused because the robot interface's joint names are not (yet known to be) the
  /// model's.
  std::uint64_t statesRefusedForNames() const {
    return refused_for_names_.load(std::memory_order_relaxed);
  }
  const std::string& jointsTopic() const { return joints_topic_.name(); }

  /// Takes the pending states (here, on the caller's thread), validates each and copies the newest
  /// accepted one so far into out. Allocates nothing.
  bool latestState(RobotStateSample& out) override;
  /// Writes the command with seq (+1 per command) and stamp_ns (the Clock now) set. A command for
  /// another joint count is dropped and counted. Allocates nothing.
  void sendCommand(const JointCommandSample& command) override;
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
  Topic<tether_RobotJoints> joints_topic_;
  WriterBinding binding_;
  ArrivalFilter<tether_RobotState, RobotStateLimits> filter_;
  Reader<tether_RobotState> reader_;
  Writer<tether_JointCommand> writer_;
  Reader<tether_RobotJoints> joints_reader_;
  RobotStateValidator validator_;
  std::string log_name_;  // "robot_server: <state topic>"
  RobotStateSample newest_;
  bool have_state_ = false;
  dds_instance_handle_t taken_from_ = 0;  // the writer of the last state taken
  tether_JointCommand outgoing_{};
  std::uint64_t command_seq_ = 0;
  LogThrottle wrong_command_log_{kNsPerSecond};
  std::vector<std::string> joint_names_;  // the model's; empty: not checked
  TimeNs first_state_ = -1;               // when the first state (of any kind) was taken
  std::atomic<JointNamesCheck> names_check_{JointNamesCheck::kNotChecked};
  std::atomic<std::uint64_t> refused_for_names_{0};

  void checkJointNames(const tether_RobotJoints& joints);
  void pollJointNames(TimeNs now);

  std::atomic<TimeNs> newest_taken_{0};
  std::atomic<bool> any_state_{false};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> rejected_{0};  // by the validator
  std::atomic<std::uint64_t> commands_sent_{0};
  std::atomic<std::uint64_t> commands_dropped_{0};
};

}  // namespace tether
