#pragma once
// The simulator's side of the robot interface on DDS, the same streams a hardware driver serves:
// publishes tether_RobotState ("tether/<robot>/state") and takes the newest valid
// tether_JointCommand ("tether/<robot>/command"), both polled from the physics thread.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "protocol/security.hpp"
#include "protocol/validation.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether {

class DdsRobotInterface {
 public:
  /// num_joints must fit tether::MAX_JOINTS; commands for another joint count are rejected.
  /// security: DDS Security for the participant (disabled by default).
  DdsRobotInterface(int domain, const std::string& robot, int num_joints, const Clock& clock,
                    const SecurityOptions& security = {});

  /// Publishes the state (allocates nothing).
  void publish(const SimState& state);

  /// Takes the pending commands and keeps the newest valid one; true when a command newer than
  /// max_age exists. Allocates nothing.
  bool poll(TimeNs max_age);
  /// tau = tau_ff + kp (q_ref - q) + kd (dq_ref - dq) of the newest command, at the state.
  void commandTorque(const SimState& state, Eigen::VectorXd& tau) const;

  std::uint64_t published() const { return seq_; }
  std::uint64_t commandsAccepted() const { return validator_.accepted(); }
  std::uint64_t commandsRejected() const { return validator_.rejects().total(); }
  std::uint64_t wrongJointCount() const { return wrong_joint_count_; }
  const std::string& stateTopic() const { return state_topic_.name(); }
  const std::string& commandTopic() const { return command_topic_.name(); }

 private:
  const Clock& clock_;
  int num_joints_;
  Participant participant_;
  Topic<tether_RobotState> state_topic_;
  Topic<tether_JointCommand> command_topic_;
  Writer<tether_RobotState> writer_;
  Reader<tether_JointCommand> reader_;
  JointCommandValidator validator_;
  tether_RobotState state_msg_{};
  tether_JointCommand command_{};
  bool have_command_ = false;
  TimeNs command_received_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t wrong_joint_count_ = 0;
  LogThrottle wrong_count_log_{kNsPerSecond};
};

}  // namespace tether
