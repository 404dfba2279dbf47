#pragma once
// The whole-body controller's settings (deploy/robot.yaml: wbc), their keys and bounds declared
// once in table() for the loader and validate().

#include "common/settings_table.hpp"

namespace tether {

struct WbcSettings {
  double rate_hz = 400.0;
  // Task gains (accelerations per unit error): natural frequency sqrt(kp), damping kd.
  double base_kp = 400.0;  // 1/s^2 on position and Euler angles
  double base_kd = 40.0;   // 1/s
  double joint_kp = 400.0;
  double joint_kd = 40.0;
  double ee_kp = 400.0;
  double ee_kd = 40.0;
  double swing_kp = 400.0;
  double swing_kd = 40.0;
  // Task weights.
  double base_weight = 100.0;
  double joint_weight = 1.0;
  double ee_weight = 10.0;
  double swing_weight = 100.0;
  double force_weight = 1e-2;          // on f_c - f_ref (1/N^2 against 1/(m/s^2)^2)
  double regularization = 1e-6;        // on every variable
  double min_normal_force = 2.0;       // N on every stance foot
  double torque_limit_fraction = 1.0;  // of the URDF effort limits
  // The drive PD sent with the torques (the robot runs it at its own rate), per N m of effort.
  double drive_kp_per_effort = 0.5;    // 1/rad
  double drive_kd_per_effort = 0.03;   // s/rad
  double drive_rate_hz = 1000.0;       // caps the drive gains for joints of small inertia
  double damping_kd_per_effort = 0.1;  // last-resort damping mode
  int qp_max_iterations = 200;
  // A stance foot's acceleration -k v_foot (1/s): brakes a foot that touched down moving.
  double stance_foot_kd = 0.0;
  // The measured external wrench at the F/T sensor in the equations of motion.
  bool external_wrench = false;             // on: stiff against contact (see deploy/robot.yaml)
  double external_wrench_cutoff_hz = 20.0;  // first-order low-pass
  double external_force_limit = 60.0;       // N: |F| clamped to this before filtering
  double external_torque_limit = 15.0;      // N m: |tau| likewise

  /// Every field's YAML key (in the wbc map) and bound.
  static const SettingsTable<WbcSettings>& table();
  /// The table's bounds, then stance_foot_kd <= rate_hz; throws std::invalid_argument naming the
  /// first bad field ("wbc.rate_hz must be within [50, 1000] Hz (got 10)").
  void validate() const;
};

}  // namespace tether
