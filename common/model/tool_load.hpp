#pragma once
// What an F/T sensor feels with nothing touching the tool: the weight of the sensor's link and of
// everything beyond it. The robot server removes it so the operator feels only the contact.

#include <string>

#include <Eigen/Core>

#include "common/model/parsed_urdf.hpp"

namespace tether {

struct ToolLoad {
  double mass = 0.0;                                     // kg
  Eigen::Vector3d com_sensor = Eigen::Vector3d::Zero();  // m, in the sensor link's frame

  /// The contact wrench (force; torque about the sensor origin), F_w, from the measured one:
  /// F_c = F - m g, tau_c = tau - (R c) x m g (the tool's own acceleration is neglected: at most
  /// m |a| = 0.32 kg x a few m/s^2 here).
  void compensate(const Eigen::Matrix3d& R_world_sensor, const Eigen::Vector3d& gravity_world,
                  Eigen::Vector3d& force_world, Eigen::Vector3d& torque_world) const;
};

/// Mass and centre of mass of sensor_link and its descendants in the URDF. Throws
/// std::runtime_error naming the file and the link when there is no such link.
ToolLoad toolLoadOf(const ParsedUrdf& urdf, const std::string& sensor_link);

}  // namespace tether
