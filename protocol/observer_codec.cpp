#include "protocol/observer_codec.hpp"

#include <algorithm>

#include "protocol/wire_enum.hpp"

namespace tether {

std::optional<ContentError> check(const tether_RobotObservation& m,
                                  const RobotStateLimits& limits) {
  ContentCheck c;
  c.require("num_joints", m.num_joints <= tether_MAX_JOINTS);
  c.require("mode", wireEnumIn(m.mode, tether_SERVER_MODE_RUNNING, tether_SERVER_MODE_NO_STATE));
  const std::size_t n = m.num_joints <= tether_MAX_JOINTS ? m.num_joints : 0;
  c.finite("q", m.q, n);
  c.finite("dq", m.dq, n);
  c.finite("base_pose_world.position", m.base_pose_world.position, 3);
  c.finite("base_pose_world.orientation", m.base_pose_world.orientation, 4);
  c.finite("base_twist_world", m.base_twist_world, 6);
  c.finite("ee_position_world", m.ee_position_world, 3);
  c.finite("ee_reference_world", m.ee_reference_world, 3);
  c.finite("x_d", m.x_d, 3);
  c.finite("v_d", m.v_d, 3);
  if (!c.finiteSoFar()) return c.verdict();
  c.each("q", m.q, n, limits.max_abs_position);
  c.each("dq", m.dq, n, limits.max_abs_velocity);
  c.norm("base_pose_world.position", m.base_pose_world.position, 3, 1e6);
  c.unitQuaternion("base_pose_world.orientation", m.base_pose_world.orientation, 1e-3);
  return c.verdict();
}

std::optional<ContentError> decodeState(const tether_RobotObservation& m,
                                        const RobotStateLimits& limits, RobotStateSample& out) {
  if (auto error = check(m, limits)) return error;
  const int n = static_cast<int>(m.num_joints);
  out.seq = m.seq;
  out.stamp_ns = m.stamp_ns;
  out.setJoints(n);
  std::copy(m.q, m.q + n, out.q.data());
  std::copy(m.dq, m.dq + n, out.dq.data());
  const tether_Pose& pose = m.base_pose_world;
  out.base_position = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  out.base_orientation = Eigen::Quaterniond(pose.orientation[0], pose.orientation[1],
                                            pose.orientation[2], pose.orientation[3]);
  out.base_linear_velocity = Eigen::Map<const Eigen::Vector3d>(m.base_twist_world);
  out.base_angular_velocity = Eigen::Map<const Eigen::Vector3d>(m.base_twist_world + 3);
  out.contact.fill(false);
  out.ft_force.setZero();
  out.ft_torque.setZero();
  return std::nullopt;
}

const char* observedModeName(tether_ServerMode mode) {
  switch (mode) {
    case tether_SERVER_MODE_RUNNING:
      return "running";
    case tether_SERVER_MODE_HOLD:
      return "hold";
    case tether_SERVER_MODE_POSTURE_HOLD:
      return "posture hold";
    case tether_SERVER_MODE_DAMPING:
      return "damping";
    case tether_SERVER_MODE_SAFE_STOP:
      return "safe stop";
    case tether_SERVER_MODE_NO_STATE:
      return "no robot state";
  }
  return "unknown";
}

std::optional<ContentError> check(const tether_OperatorRendered& m, double max_force_n,
                                  double max_torque_nm) {
  ContentCheck c;
  c.finite("force_world", m.force_world, 3);
  c.finite("measured_force_world", m.measured_force_world, 3);
  c.finite("passivity_cut_world", m.passivity_cut_world, 3);
  c.finite("torque_world", m.torque_world, 3);
  c.finite("measured_torque_world", m.measured_torque_world, 3);
  c.finite("passivity_torque_cut_world", m.passivity_torque_cut_world, 3);
  if (!c.finiteSoFar()) return c.verdict();
  c.norm("force_world", m.force_world, 3, max_force_n);
  c.norm("measured_force_world", m.measured_force_world, 3, max_force_n);
  c.norm("passivity_cut_world", m.passivity_cut_world, 3, max_force_n);
  c.norm("torque_world", m.torque_world, 3, max_torque_nm);
  c.norm("measured_torque_world", m.measured_torque_world, 3, max_torque_nm);
  c.norm("passivity_torque_cut_world", m.passivity_torque_cut_world, 3, max_torque_nm);
  return c.verdict();
}

}  // namespace tether
