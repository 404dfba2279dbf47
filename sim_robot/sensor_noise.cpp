#include "sim_robot/sensor_noise.hpp"

#include <Eigen/Geometry>

namespace tether {

SensorNoise::SensorNoise(const SimNoiseSettings& settings)
    : settings_(settings), engine_(settings.seed) {}

double SensorNoise::draw(double sigma) {
  return sigma > 0.0 ? sigma * unit_(engine_) : 0.0;
}

Eigen::Vector3d SensorNoise::draw3(double sigma) {
  const double x = draw(sigma);
  const double y = draw(sigma);
  const double z = draw(sigma);
  return Eigen::Vector3d(x, y, z);
}

void SensorNoise::apply(const SimState& truth, SimState& measured) {
  measured = truth;
  for (Eigen::Index i = 0; i < measured.joint_position.size(); ++i) {
    measured.joint_position(i) += draw(settings_.joint_position);
    measured.joint_velocity(i) += draw(settings_.joint_velocity);
  }
  measured.base_pose_world.translation += draw3(settings_.base_position);
  const Eigen::Vector3d tilt = draw3(settings_.base_orientation);
  if (tilt.norm() > 0.0) {
    measured.base_pose_world.rotation =
        Eigen::AngleAxisd(tilt.norm(), tilt.normalized()).toRotationMatrix() *
        measured.base_pose_world.rotation;
  }
  measured.base_linear_velocity_world += draw3(settings_.base_linear_velocity);
  measured.base_angular_velocity_world += draw3(settings_.base_angular_velocity);
  measured.ft_wrench_sensor.head<3>() += draw3(settings_.ft_force);
  measured.ft_wrench_sensor.tail<3>() += draw3(settings_.ft_torque);
}

}  // namespace tether
