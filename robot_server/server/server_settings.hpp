#pragma once
// The robot server's settings: deploy/robot.yaml's server, wbc and safety sections next to the
// MPC's (mpc, arm, legged_manipulator), validated through common/config.hpp so every error names
// the file, the key and the value.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "common/config.hpp"
#include "common/model/robot_setup.hpp"
#include "protocol/dds_config.hpp"
#include "protocol/security.hpp"
#include "protocol/two_port_passivity.hpp"
#include "robot_server/server/safety_settings.hpp"
#include "robot_server/teleop/teleop_settings.hpp"
#include "robot_server/teleop/walk_plan.hpp"
#include "robot_server/wbc/wbc_settings.hpp"

namespace tether {

enum class RobotLink { kInProcess, kDds };
/// "inprocess" or "dds"; throws std::invalid_argument listing them.
RobotLink parseRobotLink(const std::string& name);

struct ServerSettings {
  std::string robot_name = "sim";  // DDS topics tether/<robot_name>/...
  int domain = 0;
  RobotLink sim = RobotLink::kInProcess;
  std::string sim_config = "deploy/sim.yaml";  // the in-process simulator's settings
  double status_rate_hz = 20.0;
  double observed_rate_hz = 50.0;  // tether/<robot>/observed (0: not published)
  double mpc_latency_s = 0.014;    // lockstep: emulated MPC latency (the paper's 70 Hz)
  SecurityOptions security;        // the `security:` map; --secure overrides it
  DdsNetworkRequest network;       // the `network:` map; --interface, --peer override it
  WbcSettings wbc;
  SafetySettings safety;
  // The `passivity:` map: the robot side of the two-port layer (layer two_port) on the target.
  PassivityLayer passivity = PassivityLayer::kOff;
  TwoPortSettings two_port = robotTwoPortDefaults();
  TeleopSettings teleop;
  WalkSettings walk;  // the `walk:` map (off: the robot stands where it is)

  /// The robot (server.urdf, server.profile or --urdf, --profile), built once by selectRobot and
  /// shared by every copy of the settings.
  std::shared_ptr<const RobotSetup> robot;

  /// Builds the robot's setup (loadRobotSetup: urdf project-relative or absolute; profile empty:
  /// defaultProfilePath(urdf), else inferred). Throws UrdfError / ProfileError naming the file.
  void selectRobot(const std::string& urdf, const std::string& profile);
  /// The robot's URDF as resolved.
  const std::string& urdf() const { return robot->profile().urdf_path; }
};

/// The URDF of a robot shipped in deploy/robots (quadruped_manipulator, arm_fixed_base, ...).
std::string shippedRobotUrdf(const std::string& name);

/// Reads every section (the keys it reads are marked read).
ServerSettings readServerSettings(const ConfigNode& root);
/// Loads path and requires every key of the file to be read.
ServerSettings loadServerSettings(const std::string& path);

}  // namespace tether
