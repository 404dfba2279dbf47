#include "operator_station/link/loopback_spring_wall.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace tether {

LoopbackSpringWall::LoopbackSpringWall(const Clock& clock, SpringWallParameters parameters)
    : clock_(clock),
      parameters_(parameters),
      sim_time_(clock.now()),
      ee_position_(parameters.ee_start_world) {
  if (!(parameters_.wall_normal_world.norm() > 0))
    throw std::invalid_argument("spring wall: normal must be non-zero");
  parameters_.wall_normal_world.normalize();
  if (!(parameters_.ee_mass_kg > 0) || !(parameters_.step_s > 0) ||
      !(parameters_.one_way_delay_s >= 0)) {
    throw std::invalid_argument("spring wall: mass and step must be > 0, delay >= 0");
  }
  applied_.x_d_world = ee_position_;
}

std::string LoopbackSpringWall::describe() const {
  return fmt::format("loopback wall {} N/m, delay {} ms", parameters_.wall_stiffness_n_per_m,
                     parameters_.one_way_delay_s * 1e3);
}

Eigen::Vector3d LoopbackSpringWall::wallForce() const {
  const Eigen::Vector3d& n = parameters_.wall_normal_world;
  const double depth = (ee_position_ - parameters_.wall_point_world).dot(n);
  if (depth <= 0) return Eigen::Vector3d::Zero();
  const double normal_speed = ee_velocity_.dot(n);
  const double magnitude =
      parameters_.wall_stiffness_n_per_m * depth + parameters_.wall_damping_ns_per_m * normal_speed;
  return -std::max(0.0, magnitude) * n;  // the wall only pushes
}

void LoopbackSpringWall::advanceTo(TimeNs now) {
  const TimeNs step = secondsToNs(parameters_.step_s);
  const TimeNs delay = secondsToNs(parameters_.one_way_delay_s);
  while (sim_time_ + step <= now) {
    sim_time_ += step;
    while (!inbound_.empty() && inbound_.front().stamp_ns + delay <= sim_time_) {
      applied_ = inbound_.front();
      inbound_.pop_front();
    }
    const auto& p = parameters_;
    const Eigen::Vector3d force =
        p.tracking_stiffness_n_per_m * (applied_.x_d_world - ee_position_) +
        p.tracking_damping_ns_per_m * (applied_.v_d_world - ee_velocity_) + wallForce();
    ee_velocity_ += parameters_.step_s * force / p.ee_mass_kg;  // semi-implicit Euler
    ee_position_ += parameters_.step_s * ee_velocity_;
    WrenchSample wrench;
    wrench.seq = ++wrench_seq_;
    wrench.stamp_ns = sim_time_;
    wrench.force_world = wallForce();
    wrench.applied_target_seq = applied_.seq;
    wrench.applied_target_stamp_ns = applied_.stamp_ns;
    outbound_.push_back(wrench);
  }
}

void LoopbackSpringWall::publishTarget(const TargetCommand& target) {
  advanceTo(clock_.now());
  inbound_.push_back(target);
}

bool LoopbackSpringWall::takeWrench(WrenchSample& out) {
  advanceTo(clock_.now());
  const TimeNs delay = secondsToNs(parameters_.one_way_delay_s);
  bool any = false;
  while (!outbound_.empty() && outbound_.front().stamp_ns + delay <= clock_.now()) {
    out = outbound_.front();
    out.received_ns = clock_.now();
    outbound_.pop_front();
    any = true;
  }
  return any;
}

bool LoopbackSpringWall::takeRobotPose(RobotPoseSample& out) {
  const TimeNs now = clock_.now();
  if (last_pose_ >= 0 && now - last_pose_ < 20'000'000) return false;  // 50 Hz, like RobotStatus
  last_pose_ = now;
  out.seq = ++pose_seq_;
  out.received_ns = now;
  out.base_world.rotation =
      eulerZyxToRotation<double>(Eigen::Vector3d(parameters_.base_yaw_rad, 0, 0));
  out.base_world.translation = parameters_.base_position_world;
  out.ee_world = ee_position_;
  out.running = true;
  return true;
}

}  // namespace tether
