#pragma once
// What the haptic loop needs from the wire, independent of how it is carried (DDS to a
// robot_server, or an in-process peer for tests and demos). Vectors in the world frame F_w.

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/clock.hpp"
#include "common/se3.hpp"
#include "protocol/two_port_passivity.hpp"

namespace tether {

/// The paper's target (x_d, v_d) in F_w, as the operator sends it at the haptic rate, with the
/// extensions of its discussion: the orientation R_d and angular velocity omega_d (a device with
/// a wrist) and the acceleration a_d.
struct TargetCommand {
  std::uint64_t seq = 0;
  TimeNs stamp_ns = 0;
  Eigen::Vector3d x_d_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_d_world = Eigen::Vector3d::Zero();
  bool has_orientation = false;
  Eigen::Quaterniond orientation_d_world = Eigen::Quaterniond::Identity();  // R_d
  Eigen::Vector3d omega_d_world = Eigen::Vector3d::Zero();                  // [rad/s]
  bool has_acceleration = false;
  Eigen::Vector3d a_d_world = Eigen::Vector3d::Zero();  // [m/s^2]
  bool clutch_engaged = false;
  EnergyPacket energy;  // the operator port's two-port passivity counters (session 0: layer off)
  // Walking: whether the station walks (walk.enabled), and the operator's command to the base in
  // the robot's yaw frame F_r (zero when none: the clutch or the deadman released).
  bool walk_enabled = false;
  Eigen::Vector2d base_velocity_robot = Eigen::Vector2d::Zero();  // [m/s]
  double base_yaw_rate = 0.0;                                     // [rad/s]
};

/// The robot's F/T sensor wrench in F_w with the echo of the newest target it had applied.
struct WrenchSample {
  std::uint64_t seq = 0;
  TimeNs stamp_ns = 0;
  TimeNs received_ns = 0;  // operator clock
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_world = Eigen::Vector3d::Zero();
  std::uint64_t applied_target_seq = 0;
  TimeNs applied_target_stamp_ns = 0;
  EnergyPacket energy;  // the robot port's two-port passivity counters (session 0: layer off)
  Eigen::Vector3d target_drift = Eigen::Vector3d::Zero();  // operator's target - applied
  bool robot_walks = false;                                // the robot's walk.enabled
};

/// What the operator side needs of RobotStatus: the robot's base pose (for F_r) and end effector.
struct RobotPoseSample {
  std::uint64_t seq = 0;
  TimeNs received_ns = 0;
  Transform base_world;
  Eigen::Vector3d ee_world = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ee_rotation_world = Eigen::Matrix3d::Identity();
  bool running = false;
};

/// What the device rendered on one haptic tick, for observers (tether/<robot>/operator_rendered):
/// forces in F_w and robot newtons (before the force scaling to the device).
struct RenderedForce {
  std::uint64_t seq = 0;
  TimeNs stamp_ns = 0;
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();           // commanded to the device
  Eigen::Vector3d measured_force_world = Eigen::Vector3d::Zero();  // the robot's, rendered from
  std::uint64_t wrench_seq = 0;                                    // that wrench's (0: none)
  Eigen::Vector3d passivity_cut_world = Eigen::Vector3d::Zero();   // what the layer removed
  // The torque about the tool point likewise, in robot newton metres (zero: none rendered).
  Eigen::Vector3d torque_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d measured_torque_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d passivity_torque_cut_world = Eigen::Vector3d::Zero();
  bool clutch_engaged = false;
  bool deadman_held = true;
};

class OperatorLink {
 public:
  virtual ~OperatorLink() = default;
  virtual void publishTarget(const TargetCommand& target) = 0;
  /// Every haptic tick: what the device rendered. Must never block or allocate (a link publishes
  /// it off the haptic thread, at a bounded rate); the default drops it.
  virtual void publishRendered(const RenderedForce&) {}
  /// The newest wrench since the last call; false when nothing new arrived.
  virtual bool takeWrench(WrenchSample& out) = 0;
  /// The newest robot pose since the last call; false when nothing new arrived.
  virtual bool takeRobotPose(RobotPoseSample& out) = 0;
  virtual std::string describe() const = 0;
  /// The link as the operator should know it, in one line (offset, round trip and loss when up;
  /// why not otherwise). Not for the haptic tick: it allocates.
  virtual std::string linkStatusLine() { return "link up"; }
  /// False while the robot is unreachable, every sample is rejected or the clocks cannot be
  /// reconciled (forces fade by the renderer's feedback timeout then).
  virtual bool linkUp() const { return true; }
};

}  // namespace tether
