#pragma once
// What keeps the robot safe when the operator, the link or the MPC fails (deploy/robot.yaml:
// safety), its keys and bounds declared once in table() for the loader and validate().

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "common/settings_table.hpp"

namespace tether {

/// What an e-stop does (safety.stop): the safe stop (the WBC holds the stance and posture, and a
/// legged robot that stays stopped lowers itself to rest on its feet), or damping (no torque).
enum class StopBehaviour : std::uint8_t { kSafe, kDamping };
/// "safe" or "damping"; throws std::invalid_argument listing them.
StopBehaviour parseStopBehaviour(const std::string& name);

struct SafetySettings {
  double target_deadline_s = 0.1;  // a silent target stream beyond this puts the robot on hold
  // A target older than this (its stamp in the server's estimate of the operator's clock) is
  // stale and rejected: at least the link's one-way delay plus its jitter.
  double target_max_age_s = 0.2;
  double hold_decay_s = 0.0;    // on hold, v_d decays to zero with this time constant (0: at once)
  double resume_blend_s = 0.5;  // after a hold, the target blends back in over this time
  double max_target_speed = 1.5;  // m/s: v_d is clamped to it
  /// Workspace of x_d in the robot's yaw frame F_r (origin at the base): clamped to the box.
  Eigen::Vector3d workspace_min_robot = Eigen::Vector3d(-0.4, -0.8, -0.5);
  Eigen::Vector3d workspace_max_robot = Eigen::Vector3d(1.4, 0.8, 1.2);
  /// The orientation target (mpc.augment_orientation): R_d at most this angle from the nominal
  /// end-effector orientation (clamped along the geodesic), omega_d at most this fast.
  double max_orientation_angle_rad = 1.2;
  double max_target_angular_speed = 6.0;  // rad/s
  /// An obstacle in the world the robot must not go through (a wall), a box in F_w, when
  /// obstacle_enabled: x_d is held outside it by obstacle_margin_m, on the near side along the
  /// line from the end effector, and the base then walks no further towards it.
  bool obstacle_enabled = false;
  Eigen::Vector3d obstacle_min_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d obstacle_max_world = Eigen::Vector3d::Zero();
  double obstacle_margin_m = 0.05;
  double state_timeout_s = 0.05;  // robot state silent beyond this: no command (the driver holds)
  double log_interval_s = 1.0;    // rate limit of repeated warnings
  StopBehaviour stop = StopBehaviour::kSafe;
  // Safe stop of a legged robot: after lower_after_s stopped, the base goes down by
  // (1 - rest_height_fraction) of its height above the feet, at most rest_speed (m/s) vertically
  // on a minimum-jerk profile, feet in place; on release it stands back up the same way.
  double lower_after_s = 5.0;
  double rest_height_fraction = 0.65;
  double rest_speed = 0.04;

  /// Every field's YAML key (in the safety map) and bound.
  static const SettingsTable<SafetySettings>& table();
  /// The table's bounds, then workspace_min_robot < workspace_max_robot (and the obstacle's min
  /// below its max when enabled); throws std::invalid_argument naming the first bad field.
  void validate() const;
};

}  // namespace tether
