#pragma once
// The codec of the operator's target stream: tether_TeleopTarget <-> TargetSample, the wire sample
// checked once (finite numbers, bounds, the frame) with the field that was wrong named. What the
// robot server's target inbox and governor read is the TargetSample. Nothing here allocates.

#include <cstdint>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/clock.hpp"
#include "protocol/content_check.hpp"
#include "protocol/idl/tether.h"
#include "protocol/two_port_passivity.hpp"
#include "protocol/validation.hpp"

namespace tether {

/// The frame of a target's vectors: F_w, or the robot's yaw frame F_r.
enum class TargetFrame : std::uint8_t { kWorld, kRobotYaw };

/// The operator's target (the paper's x_d, v_d, and the optional extensions), with the echo of
/// the newest wrench the operator received and its two-port passivity counters.
struct TargetSample {
  std::uint64_t seq = 0;
  TimeNs stamp_ns = 0;  // the operator's clock at send
  TargetFrame frame = TargetFrame::kWorld;
  bool clutch_engaged = false;
  Eigen::Vector3d x_d = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();  // [m/s]
  bool has_orientation = false;
  Eigen::Quaterniond orientation_d = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_d = Eigen::Vector3d::Zero();  // [rad/s]
  bool has_acceleration = false;
  Eigen::Vector3d a_d = Eigen::Vector3d::Zero();  // [m/s^2]
  // The newest wrench the operator received: its seq (0: none), stamp (robot clock) and when the
  // operator received it (operator clock).
  std::uint64_t echo_wrench_seq = 0;
  TimeNs echo_wrench_stamp_ns = 0;
  TimeNs echo_wrench_received_ns = 0;
  EnergyPacket energy;  // session 0: the operator's layer is not two_port
  // Walking: whether the station walks (its walk.enabled), and its command to the base in the
  // robot's yaw frame F_r (zero: none).
  bool walk_enabled = false;
  Eigen::Vector2d base_velocity_robot = Eigen::Vector2d::Zero();  // [m/s]
  double base_yaw_rate = 0.0;                                     // [rad/s]
};

/// The content checks of a wire target: the vectors finite (the extensions only when flagged),
/// within limits, the frame one of the enum's, the energies non-negative, the orientation a unit
/// quaternion, the base command within its speed and yaw-rate bounds.
std::optional<ContentError> check(const tether_TeleopTarget& m, const TargetLimits& limits);
/// Checks m and, when it passes, fills out from it; out is untouched otherwise.
std::optional<ContentError> decode(const tether_TeleopTarget& m, const TargetLimits& limits,
                                   TargetSample& out);
/// Fills out from a sample already checked.
void decodeChecked(const tether_TeleopTarget& m, TargetSample& out);
/// Every field of out.
void encode(const TargetSample& s, tether_TeleopTarget& out);

}  // namespace tether
