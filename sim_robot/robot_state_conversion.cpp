#include "sim_robot/robot_state_conversion.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace tether {

void toRobotState(const SimState& state, std::uint64_t seq, TimeNs stamp, int num_joints,
                  tether_RobotState& out) {
  out.seq = seq;
  out.stamp_ns = stamp;
  out.num_joints = static_cast<std::uint32_t>(num_joints);
  for (int j = 0; j < num_joints; ++j) {
    out.q[j] = state.joint_position(j);
    out.dq[j] = state.joint_velocity(j);
    out.tau[j] = state.joint_torque(j);
  }
  const Eigen::Quaterniond orientation(state.base_pose_world.rotation);
  for (int i = 0; i < 3; ++i) {
    out.base_pose_world.position[i] = state.base_pose_world.translation(i);
    out.base_twist_world[i] = state.base_linear_velocity_world(i);
    out.base_twist_world[3 + i] = state.base_angular_velocity_world(i);
  }
  out.base_pose_world.orientation[0] = orientation.w();
  out.base_pose_world.orientation[1] = orientation.x();
  out.base_pose_world.orientation[2] = orientation.y();
  out.base_pose_world.orientation[3] = orientation.z();
  for (std::size_t k = 0; k < tether_MAX_CONTACTS; ++k) {
    out.contact[k] = k < state.feet.size() && state.feet[k].in_contact;
  }
  const Eigen::Matrix3d& R = state.ft_sensor_pose_world.rotation;
  const Eigen::Vector3d force = R * state.ft_wrench_sensor.head<3>();
  const Eigen::Vector3d torque = R * state.ft_wrench_sensor.tail<3>();
  for (int i = 0; i < 3; ++i) {
    out.ft_force_world[i] = force(i);
    out.ft_torque_world[i] = torque(i);
  }
}

int checkWireJointOrder(const SimWorld& world, const RobotModel& model) {
  const std::vector<std::string>& sim = world.jointNames();
  const std::vector<std::string>& wire = model.joint_names;
  const std::string where = "sim_robot: " + world.robot().source_path + ": ";
  if (sim != wire) {
    std::ostringstream message;
    message << where << "the simulator orders the actuated joints differently from the model ("
            << sim.size() << " vs " << wire.size() << " joints";
    for (std::size_t j = 0; j < std::min(sim.size(), wire.size()); ++j) {
      if (sim[j] != wire[j]) {
        message << "; first difference at index " << j << ": simulator '" << sim[j] << "', model '"
                << wire[j] << "'";
        break;
      }
    }
    message << "), so the robot interface's joint arrays would be misread";
    throw std::invalid_argument(message.str());
  }
  if (sim.empty() || sim.size() > tether_MAX_JOINTS) {
    throw std::invalid_argument(where + std::to_string(sim.size()) +
                                " actuated joints do not fit the wire's 1 .. MAX_JOINTS = " +
                                std::to_string(tether_MAX_JOINTS));
  }
  return static_cast<int>(sim.size());
}

}  // namespace tether
