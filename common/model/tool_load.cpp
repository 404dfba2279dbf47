#include "common/model/tool_load.hpp"

#include <stdexcept>

#include <Eigen/Geometry>

namespace tether {

namespace {

Eigen::Isometry3d toIsometry(const Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t.translation;
  T.linear() = t.rotation;
  return T;
}

/// Children in urdfdom's order (by joint name), as the sums always ran.
void accumulate(const ParsedUrdf& urdf, const UrdfLink& link,
                const Eigen::Isometry3d& T_sensor_link, double& mass,
                Eigen::Vector3d& first_moment) {
  if (link.inertial) {
    const double m = link.inertial->mass;
    mass += m;
    first_moment += m * (T_sensor_link * toIsometry(link.inertial->link_to_inertial).translation());
  }
  for (const int j : link.child_joints) {
    const UrdfJoint& joint = urdf.joints[j];
    const Eigen::Isometry3d T_child = T_sensor_link * toIsometry(joint.parent_to_joint);
    accumulate(urdf, urdf.links[joint.child_link], T_child, mass, first_moment);
  }
}

}  // namespace

void ToolLoad::compensate(const Eigen::Matrix3d& R_world_sensor,
                          const Eigen::Vector3d& gravity_world, Eigen::Vector3d& force_world,
                          Eigen::Vector3d& torque_world) const {
  const Eigen::Vector3d weight = mass * gravity_world;
  force_world -= weight;
  torque_world -= (R_world_sensor * com_sensor).cross(weight);
}

ToolLoad toolLoadOf(const ParsedUrdf& urdf, const std::string& sensor_link) {
  const int link = urdf.findLink(sensor_link);
  if (link < 0) {
    throw std::runtime_error(urdf.source_path + ": no link '" + sensor_link + "' (the F/T sensor)");
  }
  ToolLoad load;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  accumulate(urdf, urdf.links[link], Eigen::Isometry3d::Identity(), load.mass, first_moment);
  if (load.mass > 0.0) load.com_sensor = first_moment / load.mass;
  return load;
}

}  // namespace tether
