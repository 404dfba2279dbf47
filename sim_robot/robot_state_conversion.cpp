#include "sim_robot/robot_state_conversion.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "protocol/state_codec.hpp"

namespace tether {

void toRobotStateSample(const SimState& state, std::uint64_t seq, TimeNs stamp, int num_joints,
                        RobotStateSample& out) {
  out.seq = seq;
  out.stamp_ns = stamp;
  out.q = state.joint_position.head(num_joints);
  out.dq = state.joint_velocity.head(num_joints);
  out.tau = state.joint_torque.head(num_joints);
  out.base_position = state.base_pose_world.translation;
  out.base_orientation = Eigen::Quaterniond(state.base_pose_world.rotation);
  out.base_linear_velocity = state.base_linear_velocity_world;
  out.base_angular_velocity = state.base_angular_velocity_world;
  for (std::size_t k = 0; k < tether_MAX_CONTACTS; ++k) {
    out.contact[k] = k < state.feet.size() && state.feet[k].in_contact;
  }
  const Eigen::Matrix3d& R = state.ft_sensor_pose_world.rotation;
  out.ft_force = R * state.ft_wrench_sensor.head<3>();
  out.ft_torque = R * state.ft_wrench_sensor.tail<3>();
}

void toRobotState(const SimState& state, std::uint64_t seq, TimeNs stamp, int num_joints,
                  tether_RobotState& out) {
  RobotStateSample sample;
  toRobotStateSample(state, seq, stamp, num_joints, sample);
  encode(sample, out);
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
