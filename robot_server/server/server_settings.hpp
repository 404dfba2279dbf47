#pragma once
// The robot server's settings: deploy/robot.yaml's server, wbc and safety sections next to the
// MPC's (mpc, arm, legged_manipulator), validated through common/config.hpp so every error names
// the file, the key and the value.

#include <string>

#include <Eigen/Core>

#include "common/config.hpp"
#include "common/model/robot_model.hpp"
#include "protocol/security.hpp"
#include "robot_server/teleop/teleop_settings.hpp"
#include "robot_server/wbc/whole_body_controller.hpp"

namespace tether {

enum class RobotKind { kQuadrupedManipulator, kArmFixedBase };
/// "quadruped_manipulator" or "arm_fixed_base"; throws std::invalid_argument listing them.
RobotKind parseRobotKind(const std::string& name);

enum class RobotLink { kInProcess, kDds };
/// "inprocess" or "dds"; throws std::invalid_argument listing them.
RobotLink parseRobotLink(const std::string& name);

/// What keeps the robot safe when the operator, the link or the MPC fails.
struct SafetySettings {
  double target_deadline_s = 0.1;  // a silent target stream beyond this puts the robot on hold
  double hold_decay_s = 0.0;    // on hold, v_d decays to zero with this time constant (0: at once)
  double resume_blend_s = 0.5;  // after a hold, the target blends back in over this time
  double max_target_speed = 1.5;  // m/s: v_d is clamped to it
  /// Workspace of x_d in the robot's yaw frame F_r (origin at the base): clamped to the box.
  Eigen::Vector3d workspace_min_robot = Eigen::Vector3d(-0.4, -0.8, -0.5);
  Eigen::Vector3d workspace_max_robot = Eigen::Vector3d(1.4, 0.8, 1.2);
  double state_timeout_s = 0.05;  // robot state silent beyond this: damping mode
  double log_interval_s = 1.0;    // rate limit of repeated warnings
};

struct ServerSettings {
  RobotKind robot = RobotKind::kQuadrupedManipulator;
  std::string robot_name = "sim";  // DDS topics tether/<robot_name>/...
  int domain = 0;
  RobotLink sim = RobotLink::kInProcess;
  std::string sim_config = "deploy/sim.yaml";  // the in-process simulator's settings
  double status_rate_hz = 20.0;
  double mpc_latency_s = 0.014;  // lockstep: emulated MPC latency (the paper's 70 Hz)
  std::string ft_sensor_link =
      "ft_sensor";           // its weight and the tool's are removed from the wrench
  SecurityOptions security;  // the `security:` map; --secure overrides it
  WbcSettings wbc;
  SafetySettings safety;
  TeleopSettings teleop;

  /// The URDF of the robot chosen by `robot`, as configured (project-relative or absolute).
  const std::string& urdf() const {
    return robot == RobotKind::kArmFixedBase ? teleop.arm.task.urdf : teleop.legged.task.urdf;
  }
  BaseType baseType() const {
    return robot == RobotKind::kArmFixedBase ? BaseType::kFixed : BaseType::kFloating;
  }
};

/// Reads every section (the keys it reads are marked read).
ServerSettings readServerSettings(const ConfigNode& root);
/// Loads path and requires every key of the file to be read.
ServerSettings loadServerSettings(const std::string& path);

}  // namespace tether
