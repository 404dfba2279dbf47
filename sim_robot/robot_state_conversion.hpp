#pragma once
// The simulator's state as a robot interface reports it: one SimState as the RobotStateSample a
// hardware driver would measure (joints in SimWorld::jointNames() order, base orientation as a
// quaternion, the F/T wrench rotated into F_w), and as the tether_RobotState it would publish.

#include <cstdint>

#include "common/clock.hpp"
#include "common/model/robot_model.hpp"
#include "protocol/idl/tether.h"
#include "protocol/robot_samples.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether {

/// Fills every field of out, num_joints (<= tether_MAX_JOINTS) joints. Allocates nothing.
void toRobotStateSample(const SimState& state, std::uint64_t seq, TimeNs stamp, int num_joints,
                        RobotStateSample& out);
/// The same on the wire (encode of toRobotStateSample): every field of out; num_joints entries of
/// the joint arrays, the rest left as they were. Allocates nothing.
void toRobotState(const SimState& state, std::uint64_t seq, TimeNs stamp, int num_joints,
                  tether_RobotState& out);

/// The wire lists joints in RobotModel::joint_names order (protocol/robot_interface.hpp). Returns
/// the joint count once the simulator's order is that one and the count fits tether_MAX_JOINTS;
/// throws std::invalid_argument naming the URDF and the first joint that differs otherwise.
int checkWireJointOrder(const SimWorld& world, const RobotModel& model);

}  // namespace tether
