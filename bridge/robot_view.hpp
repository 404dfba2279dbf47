#pragma once
// A robot's Tether topics as the bridge's channels: the measured state through forward kinematics
// of the robot's model as /tf (every link, plus the operator's target x_d and the applied target
// as frames), the joint state, the wrench (and its arrow in the 3D scene), the target, the status,
// the link statistics, control and a log of the events people need to see (holds and why,
// dampings, control changes, e-stops).

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "bridge/channel_hub.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "common/model/robot_setup.hpp"
#include "protocol/dds.hpp"
#include "protocol/robot_samples.hpp"

namespace tether::bridge {

struct RobotViewOptions {
  std::string robot_name = "sim";
  double tf_rate_hz = 50.0;       // /tf and /joint_states: the newest state at this rate
  double wrench_rate_hz = 100.0;  // /wrench and its arrow: the newest wrench at this rate
  double target_rate_hz = 100.0;  // /target likewise
};

/// Samples taken from DDS and messages published, per stream.
struct RobotViewCounts {
  std::uint64_t states = 0, wrenches = 0, targets = 0, statuses = 0, grants = 0, estops = 0;
  std::uint64_t tf_published = 0, wrench_published = 0, log_published = 0;
};

class RobotView {
 public:
  /// The robot_server's robot (its URDF and profile: the model, the F/T frame), which outlives the
  /// view; adds the channels to hub.
  RobotView(const Participant& participant, ChannelHub& hub, const RobotSetup& robot,
            RobotViewOptions options);

  /// Takes what DDS received and publishes what is due at wall_ns (ns since the epoch).
  void poll(std::uint64_t wall_ns);

  const RobotViewCounts& counts() const { return counts_; }
  const RobotModel& model() const { return robot_.model(); }

 private:
  void onState(const tether_RobotState& s);
  void onStatus(const tether_RobotStatus& s, std::uint64_t wall_ns);
  void onGrant(const tether_ControlGrant& g, std::uint64_t wall_ns);
  void onEstop(const tether_EmergencyStop& e, std::uint64_t wall_ns);
  void publishTf(std::uint64_t wall_ns);
  void publishWrench(std::uint64_t wall_ns);
  void publishTarget(std::uint64_t wall_ns);
  void log(std::uint64_t wall_ns, int level, const std::string& message);

  const RobotSetup& robot_;
  const RobotModel& model_;
  RobotViewOptions options_;
  ChannelHub& hub_;
  RobotData data_;
  Eigen::VectorXd q_;
  int ft_frame_ = -1;

  Topic<tether_RobotState> state_topic_;
  Topic<tether_WrenchFeedback> wrench_topic_;
  Topic<tether_TeleopTarget> target_topic_;
  Topic<tether_RobotStatus> status_topic_;
  Topic<tether_ControlGrant> control_topic_;
  Topic<tether_EmergencyStop> estop_topic_;
  Reader<tether_RobotState> state_reader_;
  Reader<tether_WrenchFeedback> wrench_reader_;
  Reader<tether_TeleopTarget> target_reader_;
  Reader<tether_RobotStatus> status_reader_;
  Reader<tether_ControlGrant> control_reader_;
  Reader<tether_EmergencyStop> estop_reader_;

  ChannelId ch_tf_ = 0, ch_joints_ = 0, ch_wrench_ = 0, ch_arrow_ = 0, ch_target_ = 0,
            ch_status_ = 0, ch_link_ = 0, ch_control_ = 0, ch_log_ = 0, ch_description_ = 0;

  RobotStateSample state_;
  tether_WrenchFeedback wrench_{};
  tether_TeleopTarget target_{};
  bool have_state_ = false, new_state_ = false, have_wrench_ = false, new_wrench_ = false,
       have_target_ = false, new_target_ = false;
  std::uint64_t next_tf_ = 0, next_wrench_ = 0, next_target_ = 0;
  // what the log said last
  int last_mode_ = -1;
  std::string last_message_;
  std::uint64_t last_grant_seq_ = 0;
  int last_change_ = -1;
  std::string last_holder_;
  bool warned_joints_ = false;
  bool warned_content_ = false;
  RobotViewCounts counts_;
};

}  // namespace tether::bridge
