// useRobotSetup (sim_config.hpp): the simulated robot from a robot setup.

#include "sim_robot/sim_config.hpp"

namespace tether {

void useRobotSetup(SimSettings& settings, const RobotSetup& robot) {
  const RobotProfile& profile = robot.profile();
  const RobotModel& model = robot.model();
  settings.urdf_path = profile.urdf_path;
  settings.base_type = profile.base;
  settings.foot_links = profile.feet;
  settings.ft_sensor_link = profile.ft_sensor.value_or("");
  settings.self_collision_exclude = profile.collision_exclude;
  settings.mesh_collision = profile.mesh_collision;
  SimStartPose start;
  const Eigen::VectorXd& q = model.nominal_configuration;
  for (std::size_t j = 0; j < model.joint_names.size(); ++j) {
    start.joints.emplace_back(model.joint_names[j],
                              q(model.num_base_dofs + static_cast<Eigen::Index>(j)));
  }
  if (model.base_type == BaseType::kFloating) {
    start.base_pose_world.translation = q.head<3>();
    start.base_pose_world.rotation = eulerZyxToRotation<double>(Eigen::Vector3d(q.segment<3>(3)));
  }
  settings.start = start;
  if (profile.base == BaseType::kFixed) settings.block_enabled = false;
}

}  // namespace tether
