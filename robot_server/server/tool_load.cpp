#include "robot_server/server/tool_load.hpp"

#include <stdexcept>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Geometry>

namespace tether {

namespace {

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  T.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return T;
}

void accumulate(const urdf::Link& link, const Eigen::Isometry3d& T_sensor_link, double& mass,
                Eigen::Vector3d& first_moment) {
  if (link.inertial) {
    const double m = link.inertial->mass;
    mass += m;
    first_moment += m * (T_sensor_link * toIsometry(link.inertial->origin).translation());
  }
  for (const auto& child : link.child_links) {
    const Eigen::Isometry3d T_child =
        T_sensor_link * toIsometry(child->parent_joint->parent_to_joint_origin_transform);
    accumulate(*child, T_child, mass, first_moment);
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

ToolLoad toolLoadFromUrdf(const std::string& urdf_path, const std::string& sensor_link) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) throw std::runtime_error(urdf_path + ": cannot be parsed as URDF");
  const urdf::LinkConstSharedPtr link = model->getLink(sensor_link);
  if (!link) {
    throw std::runtime_error(urdf_path + ": no link '" + sensor_link + "' (the F/T sensor)");
  }
  ToolLoad load;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  accumulate(*link, Eigen::Isometry3d::Identity(), load.mass, first_moment);
  if (load.mass > 0.0) load.com_sensor = first_moment / load.mass;
  return load;
}

}  // namespace tether
