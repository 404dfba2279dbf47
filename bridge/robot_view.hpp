#pragma once
// A robot's Tether topics as the bridge's channels: the robot's pose through forward kinematics of
// the robot's model as /tf (every link, plus the operator's target x_d, the applied target and the
// WBC's end-effector reference as frames) and the joint state, both from the robot server's
// estimate (the observer stream `observed`) or, while none arrives, from the driver's `state`
// stream; the WBC's end-effector reference, the wrench (and its arrow in the 3D scene), the force
// the operator's device renders (and its arrow), the target, the status, the link statistics,
// control and a log of the events people need to see (holds and why, dampings, control changes,
// e-stops, the pose's source).

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "bridge/channel_hub.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "common/model/robot_setup.hpp"
#include "protocol/dds.hpp"
#include "protocol/rate_limiter.hpp"
#include "protocol/robot_samples.hpp"

namespace tether::bridge {

struct RobotViewOptions {
  std::string robot_name = "sim";
  double tf_rate_hz = 50.0;       // /tf and /joint_states: the newest state at this rate
  double wrench_rate_hz = 100.0;  // /wrench and its arrow: the newest wrench at this rate
  double target_rate_hz = 100.0;  // /target likewise
  // /tf and /joint_states come from the server's estimate while one arrived within this long,
  // from the driver's state otherwise.
  double observed_timeout_s = 0.5;
};

/// Where /tf and /joint_states come from.
enum class PoseSource { kNone, kObserved, kState };
const char* poseSourceName(PoseSource source);  // "none", "observed", "state"

/// Samples taken from DDS and messages published, per stream.
struct RobotViewCounts {
  std::uint64_t states = 0, wrenches = 0, targets = 0, statuses = 0, grants = 0, estops = 0;
  std::uint64_t observations = 0, rendered = 0;
  std::uint64_t tf_published = 0, wrench_published = 0, log_published = 0;
  std::uint64_t tf_from_observed = 0, tf_from_state = 0, source_changes = 0;
  std::uint64_t ee_reference_published = 0, operator_force_published = 0;
  std::uint64_t malformed = 0;  // samples of any stream refused by their content, not shown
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
  PoseSource source() const { return source_; }

 private:
  /// True when `problem` (what a content check found) is not empty: the sample of `what` ("a
  /// target from the operator") is counted and not shown, said once per stream (`said`).
  bool refused(const std::string& problem, bool& said, const char* what);
  void onState(const tether_RobotState& s);
  void onObservation(const tether_RobotObservation& o, std::uint64_t wall_ns);
  void onRendered(const tether_OperatorRendered& r);
  PoseSource selectSource(std::uint64_t wall_ns) const;
  void publishEeReference(std::uint64_t wall_ns);
  void publishOperatorForce(std::uint64_t wall_ns);
  /// An arrow from the F/T frame along f (1 cm per newton) as a SceneUpdate on channel.
  void publishArrow(ChannelId channel, std::uint64_t wall_ns, const char* id, const double* f,
                    double r, double g, double b);
  void onStatus(const tether_RobotStatus& s, std::uint64_t wall_ns);
  void onGrant(const tether_ControlGrant& g, std::uint64_t wall_ns);
  void onEstop(const tether_EmergencyStop& e, std::uint64_t wall_ns);
  void publishTf(std::uint64_t wall_ns, PoseSource source);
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
  Topic<tether_RobotObservation> observed_topic_;
  Topic<tether_OperatorRendered> rendered_topic_;
  Reader<tether_RobotState> state_reader_;
  Reader<tether_WrenchFeedback> wrench_reader_;
  Reader<tether_TeleopTarget> target_reader_;
  Reader<tether_RobotStatus> status_reader_;
  Reader<tether_ControlGrant> control_reader_;
  Reader<tether_EmergencyStop> estop_reader_;
  Reader<tether_RobotObservation> observed_reader_;
  Reader<tether_OperatorRendered> rendered_reader_;

  ChannelId ch_tf_ = 0, ch_joints_ = 0, ch_wrench_ = 0, ch_arrow_ = 0, ch_target_ = 0,
            ch_status_ = 0, ch_link_ = 0, ch_control_ = 0, ch_log_ = 0, ch_description_ = 0,
            ch_ee_reference_ = 0, ch_operator_force_ = 0, ch_operator_arrow_ = 0;

  RobotStateSample state_;
  tether_WrenchFeedback wrench_{};
  tether_TeleopTarget target_{};
  bool have_state_ = false, new_state_ = false, have_wrench_ = false, new_wrench_ = false,
       have_target_ = false, new_target_ = false;
  // The server's estimate (observed) and the operator's rendered force.
  RobotStateSample observed_state_;
  tether_RobotObservation observation_{};
  tether_OperatorRendered rendered_{};
  bool have_observation_ = false, new_observation_ = false, new_ee_reference_ = false,
       have_rendered_ = false, new_rendered_ = false, have_pose_ = false;
  std::uint64_t last_observation_ns_ = 0;
  PoseSource source_ = PoseSource::kNone;
  // /tf and the channels at its rates: on a grid (a source at the channel's own rate is not
  // halved by its jitter).
  RateLimiter tf_limit_, ee_reference_limit_, operator_force_limit_;
  std::uint64_t next_wrench_ = 0, next_target_ = 0;
  // what the log said last
  int last_mode_ = -1;
  std::string last_message_;
  std::uint64_t last_grant_seq_ = 0;
  int last_change_ = -1;
  std::string last_holder_;
  bool warned_joints_ = false;
  bool warned_content_ = false;
  bool warned_observed_joints_ = false;
  bool warned_observed_content_ = false;
  bool warned_rendered_content_ = false;
  bool warned_target_content_ = false;
  bool warned_wrench_content_ = false;
  bool warned_status_content_ = false;
  RobotViewCounts counts_;
};

}  // namespace tether::bridge
