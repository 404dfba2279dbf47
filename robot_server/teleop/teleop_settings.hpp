#pragma once
// The teleoperation MPC's settings (deploy/robot.yaml: mpc, arm, legged_manipulator), validated
// through common/config.hpp so every error names the file, the key and the value.

#include <string>

#include <Eigen/Core>

#include "common/config.hpp"
#include "common/model/robot_profile.hpp"
#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/ocp/relaxed_barrier.hpp"
#include "robot_server/teleop/controller_mode.hpp"
#include "robot_server/teleop/gait.hpp"

namespace tether {

struct TeleopMpcSettings {
  ControllerMode mode = ControllerMode::kAugmented;
  double horizon = 1.0;         // s
  double node_spacing = 0.02;   // s
  int iterations_per_call = 1;  // warm-started calls
  int cold_start_iterations = 30;
  int threads = 2;             // LQ approximation workers
  int oracle_iterations = 30;  // oracle: iterations per tick (to convergence)

  int numNodes() const;
  MpcSettings toMpcSettings() const;
};

/// Terms shared by both kinds of robot. The robot itself (its URDF and its profile: end effector,
/// feet, F/T link, self-collision bodies, friction) is server.urdf / server.profile, built once as
/// a RobotSetup (common/model/robot_setup.hpp).
struct EndEffectorTaskSettings {
  Eigen::Vector3d ee_position_weight = Eigen::Vector3d::Constant(200.0);
  /// Q_ee,p while the operator sends an orientation (with augment.orientation_target_weight > 0;
  /// zero: ee_position_weight whatever the operator sends).
  Eigen::Vector3d ee_position_target_weight = Eigen::Vector3d::Zero();
  double ee_orientation_weight = 5.0;
  double joint_posture_weight = 0.5;
  double joint_velocity_weight = 0.5;  // R on v_j
  RelaxedBarrier limit_barrier{0.1, 0.02};
  /// The paper's proposed extensions of the augmented state, both off by default (deploy/robot.yaml
  /// mpc.augment_acceleration, mpc.augment_orientation set them for both robots): a_d after v_d;
  /// (theta_d, omega_d), the end-effector orientation target the orientation cost then tracks.
  TargetExtensions augment{};
};

struct ArmTaskSettings {
  EndEffectorTaskSettings task;
};

struct LeggedTaskSettings {
  EndEffectorTaskSettings task;
  double contact_force_weight = 1e-3;  // R on the forces around gravity compensation
  double base_position_weight = 50.0;  // soft nominal posture of the base
  double base_orientation_weight = 50.0;
  double momentum_weight = 5.0;
  RelaxedBarrier friction_barrier{0.1, 5.0};      // on mu f_z - |f_t| (N)
  RelaxedBarrier collision_barrier{0.01, 0.001};  // on signed distances (m), OCS2-like
  double collision_margin = 0.03;  // m, the soft buffer around the profile's obstacles
  GaitSettings gait;               // standing unless gait: trot
};

struct TeleopSettings {
  TeleopMpcSettings mpc;
  ArmTaskSettings arm;
  LeggedTaskSettings legged;
};

/// Reads mpc, arm and legged_manipulator from root (the keys it reads are marked read).
TeleopSettings readTeleopSettings(const ConfigNode& root);

}  // namespace tether
