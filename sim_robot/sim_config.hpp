#pragma once
// Settings of a simulated scene: the robot, the physics, the ground, the wooden block, further
// static boxes, sensor noise and the bring-up hold controller (deploy/sim.yaml).

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/config.hpp"
#include "common/deploy_files.hpp"
#include "common/model/robot_model.hpp"
#include "common/model/robot_profile.hpp"
#include "common/model/robot_setup.hpp"
#include "common/se3.hpp"
#include "protocol/dds_config.hpp"

namespace tether {

/// A static box of the scene (the wooden block is one with its contact softness set).
struct SimBoxSettings {
  std::string name;
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();  // box centre
  Eigen::Vector3d euler_zyx = Eigen::Vector3d::Zero();       // (yaw, pitch, roll)
  Eigen::Vector3d size = Eigen::Vector3d(0.2, 0.2, 0.2);     // full edge lengths
  double friction = 0.8;
  /// Contact stiffness (N/m) and damping (N s/m); stiffness 0 keeps Bullet's rigid contact.
  double contact_stiffness = 0.0;
  double contact_damping = 0.0;
};

/// Standard deviations of the white Gaussian noise added to the measured outputs (0: none).
struct SimNoiseSettings {
  std::uint64_t seed = 1;
  double joint_position = 0.0;         // rad or m
  double joint_velocity = 0.0;         // rad/s or m/s
  double base_position = 0.0;          // m
  double base_orientation = 0.0;       // rad, per axis of a small rotation
  double base_linear_velocity = 0.0;   // m/s
  double base_angular_velocity = 0.0;  // rad/s
  double ft_force = 0.0;               // N
  double ft_torque = 0.0;              // N m
  bool enabled() const;
};

/// Joint-space PD around the nominal pose plus gravity compensation; gains scale with each
/// joint's effort limit so that the 85 N m leg drives and the 12 N m wrist get matching stiffness.
struct HoldSettings {
  double kp_per_effort = 3.5;   // (N m / rad) per (N m)
  double kd_per_effort = 0.12;  // (N m s / rad) per (N m)
};

/// A 0.3 x 0.4 x 0.4 m block 0.9 m ahead, soft enough that contact forces build up over
/// millimetres (3e4 N/m, 300 N s/m).
SimBoxSettings defaultBlock();

/// Where the robot starts (the profile's nominal): joints by name, the others at 0, and the root
/// link pose of a floating base.
struct SimStartPose {
  std::vector<std::pair<std::string, double>> joints;
  Transform base_pose_world;
};

struct SimSettings {
  std::string source = "defaults";  // where the settings came from, for messages

  // robot
  std::string urdf_path = deployFile("robots/quadruped_manipulator.urdf");
  BaseType base_type = BaseType::kFloating;
  std::vector<std::string> foot_links = {"LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"};
  std::string ft_sensor_link = "ft_sensor";  // empty: no F/T sensor (a zero wrench)
  MeshCollision mesh_collision = MeshCollision::kConvexHull;
  /// Set: SimWorld starts the robot there; unset: at q = 0 with the root at the origin (callers
  /// then reset it to the URDF's nominal, as sim_robot and InProcessRobot do).
  std::optional<SimStartPose> start;

  // physics
  double rate_hz = 1000.0;  // 100 .. 4000
  int solver_iterations = 50;
  /// The solver stops early once an iteration changes the impulses by less than this
  /// (sum of squares, (N s)^2); 0 always runs solver_iterations.
  double solver_residual_threshold = 1e-12;
  Eigen::Vector3d gravity_world = Eigen::Vector3d(0.0, 0.0, -9.81);
  /// Bullet's btMultiBody damping (default 0.04 there) scales every link velocity each step;
  /// 0 keeps the rigid-body dynamics exact.
  double linear_damping = 0.0;
  double angular_damping = 0.0;
  /// Bullet clamps every generalized velocity to this after each step (default 100 there): a
  /// guard against blow-ups well above the drives' limits, not a model of them.
  double max_coordinate_velocity = 50.0;
  bool self_collision = true;
  /// Link pairs that never collide, besides adjacent ones (an SRDF's disable_collisions); for the
  /// quadruped, deploy/sim.yaml lists the thighs against the base: they are flush with the base
  /// sides (y = 0.15 m) and would touch whenever a thigh swings over the base.
  std::vector<std::pair<std::string, std::string>> self_collision_exclude;
  double link_friction = 1.0;  // Bullet multiplies the two bodies' coefficients

  // scene
  double ground_height = 0.0;
  double ground_friction = 0.8;
  bool block_enabled = true;
  SimBoxSettings block = defaultBlock();
  std::vector<SimBoxSettings> static_boxes;

  SimNoiseSettings noise;
  HoldSettings hold;

  // process (sim_robot)
  double report_interval_s = 1.0;
  int publish_decimation = 1;  // publish every n-th physics step
  DdsNetworkRequest network;   // network: (sim_robot --dds); --interface, --peer override it

  double timeStep() const { return 1.0 / rate_hz; }
};

/// Reads deploy/sim.yaml-style settings; throws ConfigError naming the file and the key.
SimSettings loadSimSettings(const std::string& path);
/// The same scene for a fixed-base robot (e.g. arm_fixed_base.urdf): no feet, no block to reach
/// over, and no self-collision exclusions (they name the quadruped's links).
void useFixedBaseRobot(SimSettings& settings, const std::string& urdf_path);
/// The robot of a setup instead of the robot section: its URDF, base, feet, F/T link (none: a
/// zero wrench), self-collision exclusions, mesh mode and nominal start (the model's
/// nominal_configuration); a fixed base also drops the block, as useFixedBaseRobot.
void useRobotSetup(SimSettings& settings, const RobotSetup& robot);
/// The same from YAML text (source_name stands for the file in messages).
SimSettings simSettingsFromString(const std::string& text, const std::string& source_name);
/// Checks ranges that span several keys; throws ConfigError naming settings.source.
void validateSimSettings(const SimSettings& settings);

}  // namespace tether
