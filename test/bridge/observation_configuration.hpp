#pragma once
// The model's configuration of a RobotObservation, as model_info --base floating takes it and the
// bridge's /joint_states carries it: the base position, its ZYX Euler angles (yaw, pitch, roll)
// from the quaternion, the joints.

#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/rotations.hpp"
#include "protocol/idl/tether.h"

namespace tether::test {

inline std::vector<double> configurationOf(const tether_RobotObservation& o) {
  const tether_Pose& p = o.base_pose_world;
  const Eigen::Quaterniond q(p.orientation[0], p.orientation[1], p.orientation[2],
                             p.orientation[3]);
  const Eigen::Vector3d euler = quaternionToEulerZyx(q);
  std::vector<double> values = {p.position[0], p.position[1], p.position[2],
                                euler(0),      euler(1),      euler(2)};
  for (std::uint32_t i = 0; i < o.num_joints; ++i) values.push_back(o.q[i]);
  return values;
}

/// The values comma-separated, each to 17 significant digits (model_info's --q).
inline std::string commaSeparated(const std::vector<double>& values) {
  std::string text;
  for (double v : values) {
    char buffer[40];
    std::snprintf(buffer, sizeof(buffer), "%.17g", v);
    if (!text.empty()) text += ',';
    text += buffer;
  }
  return text;
}

}  // namespace tether::test
