#pragma once
// An in-process stand-in for the robot, for tests and demos without robot_server: a point end
// effector (mass, PD toward the received x_d with v_d feed-forward) in front of a stiff spring
// wall, returning the wall's force on the end effector as the F/T wrench, with a configurable
// one-way delay each way. It runs on the operator's clock, ticking with the haptic loop.

#include <deque>

#include "operator_station/link/operator_link.hpp"

namespace tether {

struct SpringWallParameters {
  Eigen::Vector3d wall_point_world = Eigen::Vector3d(0.75, 0.0, 0.0);
  Eigen::Vector3d wall_normal_world = Eigen::Vector3d::UnitX();  // points into the wall
  double wall_stiffness_n_per_m = 5000.0;
  double wall_damping_ns_per_m = 20.0;
  double ee_mass_kg = 2.0;
  double tracking_stiffness_n_per_m = 1500.0;
  double tracking_damping_ns_per_m = 110.0;
  Eigen::Vector3d ee_start_world = Eigen::Vector3d(0.6, 0.0, 0.5);
  double base_yaw_rad = 0.0;
  Eigen::Vector3d base_position_world = Eigen::Vector3d(0.0, 0.0, 0.5);
  double one_way_delay_s = 0.0;
  double step_s = 0.001;
};

class LoopbackSpringWall final : public OperatorLink {
 public:
  LoopbackSpringWall(const Clock& clock, SpringWallParameters parameters);

  void publishTarget(const TargetCommand& target) override;
  bool takeWrench(WrenchSample& out) override;
  bool takeRobotPose(RobotPoseSample& out) override;
  std::string describe() const override;

  const Eigen::Vector3d& eePosition() const { return ee_position_; }
  /// The wall's force on the end effector (F_w) now.
  Eigen::Vector3d wallForce() const;

 private:
  void advanceTo(TimeNs now);

  const Clock& clock_;
  SpringWallParameters parameters_;
  TimeNs sim_time_;
  Eigen::Vector3d ee_position_, ee_velocity_ = Eigen::Vector3d::Zero();
  TargetCommand applied_;
  std::deque<TargetCommand> inbound_;  // targets in flight to the robot
  std::deque<WrenchSample> outbound_;  // wrenches in flight to the operator
  std::uint64_t wrench_seq_ = 0;
  std::uint64_t pose_seq_ = 0;
  TimeNs last_pose_ = -1;
};

}  // namespace tether
