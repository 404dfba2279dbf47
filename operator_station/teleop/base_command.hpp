#pragma once
// The operator's command to the robot's base: a velocity in the robot's yaw frame F_r and a yaw
// rate. It comes from a second input beside the haptic device (gamepad sticks, the keyboard) or
// from the haptic device's rate band at its workspace edge (teleop/rate_band.hpp).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace tether {

struct BaseCommand {
  Eigen::Vector2d velocity_robot = Eigen::Vector2d::Zero();  // (v_x, v_y) [m/s] in F_r
  double yaw_rate = 0.0;                                     // [rad/s], positive to the left

  bool isZero() const { return velocity_robot.isZero(0.0) && yaw_rate == 0.0; }
};

/// The command moved towards `goal` by at most max_accel * dt in velocity and max_yaw_accel * dt
/// in yaw rate: what the robot is asked to do never jumps, whatever the input does.
inline BaseCommand rateLimited(const BaseCommand& current, const BaseCommand& goal,
                               double max_accel, double max_yaw_accel, double dt) {
  BaseCommand next;
  const Eigen::Vector2d dv = goal.velocity_robot - current.velocity_robot;
  const double step = max_accel * dt;
  next.velocity_robot =
      dv.norm() <= step ? goal.velocity_robot : current.velocity_robot + dv * (step / dv.norm());
  const double dyaw = goal.yaw_rate - current.yaw_rate;
  next.yaw_rate = current.yaw_rate + std::clamp(dyaw, -max_yaw_accel * dt, max_yaw_accel * dt);
  return next;
}

}  // namespace tether
