#pragma once
// The target governor: the operator's newest sample -> the target the robot follows this tick
// (hold, workspace and speed clamp, resume blend, then the robot side of the two-port passivity
// layer with its drift compensation), position and orientation alike.

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "common/log.hpp"
#include "protocol/target_codec.hpp"
#include "protocol/two_port_passivity.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"

namespace tether {

/// Why the robot does not follow the operator right now.
enum class HoldReason : std::uint8_t {
  kNone,
  kNoOperator,      // no valid target yet
  kTargetSilent,    // beyond the deadline
  kClutchReleased,  // the operator let go
  kShutdown,        // the server is stopping
  kEstop,           // the safe stop (the WBC holds the posture; x_d frozen for the MPC)
};
const char* holdReasonName(HoldReason reason);

/// A validated operator sample and when it arrived (server clock).
struct ReceivedTarget {
  TargetSample sample;
  TimeNs received = 0;
};

/// Where the robot's yaw frame F_r is this tick (F_w; zero for a fixed base).
struct YawFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

/// The target the robot follows this tick, and the operator's sample it came from.
struct AppliedTarget {
  TargetState state;  // F_w
  HoldReason hold_reason = HoldReason::kNoOperator;
  std::uint64_t seq = 0;  // the sample applied last (0: none yet)
  TimeNs stamp = 0;       // its stamp (operator clock) and reception time (server clock)
  TimeNs received = 0;
  // What happened this tick (for the counters).
  bool entered_hold = false;
  bool clamped = false;        // outside the workspace, too fast, or held off the obstacle
  bool obstacle_held = false;  // held outside safety.obstacle_*_world (the base walks no nearer)
  // The two-port layer: the operator's target - the applied one (F_w), and whether it cut the
  // operator's motion this tick.
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  bool passivity_limited = false;
  // Walking: the operator's base command, (v_x, v_y) [m/s] in F_r and the yaw rate [rad/s], as
  // sent while the target is followed; zero on any hold (a silent or stale stream, the clutch
  // released, an e-stop, the shutdown), so only a live, engaged operator moves the base.
  Eigen::Vector3d base_command = Eigen::Vector3d::Zero();
  bool operator_walks = false;  // the newest sample's walk_enabled
};

/// The robot side of the passivity layer (deploy/robot.yaml: passivity).
struct TargetPassivity {
  PassivityLayer layer = PassivityLayer::kOff;  // two_port acts here; off and one_port do not
  TwoPortSettings two_port;
  double tick_s = 0.0025;  // the WBC tick
};

class TargetGovernor {
 public:
  /// shape_extras: the MPC has the mpc.augment_* blocks (a_d, theta_d, omega_d) to fill;
  /// rotation_ref: the end-effector orientation theta_d = 0 stands for.
  TargetGovernor(const SafetySettings& safety, bool shape_extras,
                 const Eigen::Matrix3d& rotation_ref, const TargetPassivity& passivity = {});

  /// This tick's target. newest: the sample received since the last call (nullptr: none new);
  /// forced: a hold the server imposes (kShutdown, kEstop; kNone: none); ee_position: the measured
  /// end-effector (F_w), where a hold freezes x_d; frame: the robot's yaw frame, for the workspace
  /// and targets sent in it; contact_force, contact_torque: the measured contact force and torque
  /// about the tool point (F_w) this tick's wrench carries.
  const AppliedTarget& update(const ReceivedTarget* newest, HoldReason forced, TimeNs now,
                              const Eigen::Vector3d& ee_position, const YawFrame& frame,
                              const Eigen::Vector3d& contact_force = Eigen::Vector3d::Zero(),
                              const Eigen::Vector3d& contact_torque = Eigen::Vector3d::Zero());
  const AppliedTarget& applied() const { return applied_; }
  /// The newest valid sample received, followed or not (sample.seq 0: none yet).
  const ReceivedTarget& newestReceived() const { return target_; }
  /// The robot port's energy fields for the wrench (session 0 when the two-port layer is off).
  EnergyPacket energyPacket() const;

 private:
  HoldReason holdReason(HoldReason forced, TimeNs now) const;
  void hold(HoldReason reason, TimeNs now, const Eigen::Vector3d& ee_position);
  /// The operator's position target inside the workspace and the speed limit (F_w).
  void clampToWorkspace(const YawFrame& frame, TimeNs now, Eigen::Vector3d& x, Eigen::Vector3d& v);
  /// x held outside the obstacle (safety.obstacle_*_world and its margin) where the line from the
  /// end effector enters it, v zero then.
  void keepOutOfObstacle(const Eigen::Vector3d& ee_position, TimeNs now, Eigen::Vector3d& x,
                         Eigen::Vector3d& v);
  /// After a hold: the blend from the held target starts.
  void resume(TimeNs now);
  /// Into s of the resume blend (1: the operator's target as it is).
  double blend(TimeNs now, Eigen::Vector3d& x, Eigen::Vector3d& v);
  TargetExtras operatorExtras(const YawFrame& frame, bool as_sent, double s, TimeNs now);
  /// The orientation target within safety.max_orientation_angle_rad of the nominal and the
  /// angular speed limit; returns whether it clamped.
  bool clampOrientation(TargetExtras& extras) const;
  /// The two-port layer on the governed target x, v (F_w): the applied target and its velocity.
  void applyPassivity(const Eigen::Vector3d& contact_force, Eigen::Vector3d& x, Eigen::Vector3d& v);
  /// Its rotational axes on the orientation target (theta_d, omega_d) of the MPC's extras.
  void applyRotationPassivity(const Eigen::Vector3d& contact_torque, TargetExtras& extras);

  SafetySettings safety_;
  bool shape_extras_;
  Eigen::Matrix3d rotation_ref_;
  LogThrottle warn_throttle_;
  double tick_s_;
  std::optional<RobotPortPassivity> two_port_;
  bool said_no_energy_ = false;  // logged that the operator sends no passivity energy
  bool said_inside_obstacle_ = false;

  ReceivedTarget target_;
  bool have_target_ = false;
  AppliedTarget applied_;
  bool hold_started_ = false;
  Eigen::Vector3d hold_x_ = Eigen::Vector3d::Zero(), hold_v_ = Eigen::Vector3d::Zero();
  TimeNs hold_since_ = 0;
  bool blending_ = false;
  TimeNs blend_since_ = 0;
  Eigen::Vector3d blend_from_ = Eigen::Vector3d::Zero();        // x_d when the blend started
  Eigen::Vector3d theta_blend_from_ = Eigen::Vector3d::Zero();  // theta_d likewise
};

}  // namespace tether
