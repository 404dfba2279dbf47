#pragma once
// The simulator's side of the robot interface on DDS, the same streams a hardware driver serves:
// publishes tether_RobotState ("tether/<robot>/state") and takes the newest valid
// tether_JointCommand ("tether/<robot>/command"), both polled from the physics thread. Commands are
// judged on arrival (joint count, content) and taken only from the robot server bound to: the
// participant of the first writer whose valid command arrives, kept while that writer is alive,
// replaced only after it is lost (a restarted robot_server then drives again). Others' commands
// are refused before they reach the reader's keep-last slot, counted and named once in the log.
// With joint names it also publishes tether_RobotJoints ("tether/<robot>/joints", reliable,
// transient-local) once, for the robot server to check them against its model.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "protocol/arrival_filter.hpp"
#include "protocol/dds.hpp"
#include "protocol/robot_samples.hpp"
#include "protocol/security.hpp"
#include "protocol/validation.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether {

class DdsRobotInterface {
 public:
  /// num_joints must fit tether::MAX_JOINTS; commands for another joint count are rejected.
  /// security: DDS Security for the participant (disabled by default).
  /// Publishes no joint names (a driver that does not: the server then checks the count only).
  DdsRobotInterface(int domain, const std::string& robot, int num_joints, const Clock& clock,
                    const SecurityOptions& security = {});
  /// Publishes joint_names (the order of the state's arrays) and model_name (the URDF's robot
  /// name) on the joints topic. Throws std::invalid_argument for a name longer than 63 bytes.
  DdsRobotInterface(int domain, const std::string& robot,
                    const std::vector<std::string>& joint_names, const std::string& model_name,
                    const Clock& clock, const SecurityOptions& security = {});

  /// Publishes the state (allocates nothing).
  void publish(const SimState& state);

  /// Takes the pending commands and keeps the newest valid one; true when a command newer than
  /// max_age exists. Allocates nothing.
  bool poll(TimeNs max_age);
  /// tau = tau_ff + kp (q_ref - q) + kd (dq_ref - dq) of the newest command, at the state.
  void commandTorque(const SimState& state, Eigen::VectorXd& tau) const;

  std::uint64_t published() const { return seq_; }
  std::uint64_t commandsAccepted() const { return validator_.accepted(); }
  /// Refused on arrival (content, another writer) or by the validator (freshness, sequence); a
  /// wrong joint count is counted apart.
  std::uint64_t commandsRejected() const {
    return validator_.rejects().total() + filter_.rejects().counts().total() +
           filter_.rejects().foreign();
  }
  std::uint64_t wrongJointCount() const { return filter_.rejects().wrongJointCount(); }
  /// Commands refused because another writer is bound.
  std::uint64_t foreignCommands() const { return filter_.rejects().foreign(); }
  /// The command writer bound to; its participant once poll() has named it.
  const WriterBinding& commandBinding() const { return binding_; }
  /// The newest accepted command (zero before the first).
  const JointCommandSample& command() const { return command_; }
  /// Sender restarts the validator refused (see SampleGate).
  std::uint64_t restartsRefused() const { return validator_.restartsRefused(); }
  const std::string& stateTopic() const { return state_topic_.name(); }
  const std::string& commandTopic() const { return command_topic_.name(); }
  const std::string& jointsTopic() const { return joints_topic_.name(); }

 private:
  const Clock& clock_;
  int num_joints_;
  Participant participant_;
  Topic<tether_RobotState> state_topic_;
  Topic<tether_JointCommand> command_topic_;
  Topic<tether_RobotJoints> joints_topic_;
  Writer<tether_RobotState> writer_;
  std::unique_ptr<Writer<tether_RobotJoints>> joints_writer_;  // with joint names only
  WriterBinding binding_;
  ArrivalFilter<tether_JointCommand, JointCommandLimits> filter_;
  Reader<tether_JointCommand> reader_;
  JointCommandValidator validator_;
  RobotStateSample state_{};
  tether_RobotState state_msg_{};
  JointCommandSample command_;
  bool have_command_ = false;
  TimeNs command_received_ = 0;
  dds_instance_handle_t taken_from_ = 0;  // the writer of the last command taken
  std::uint64_t seq_ = 0;
  std::string log_name_;  // "sim_robot: <command topic>"
};

}  // namespace tether
