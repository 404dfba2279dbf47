#include "protocol/target_codec.hpp"

#include <cstdint>

#include "protocol/wire_enum.hpp"

namespace tether {
namespace {

void put(const Eigen::Vector3d& v, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = v(i);
}

}  // namespace

std::optional<ContentError> check(const tether_TeleopTarget& m, const TargetLimits& limits) {
  ContentCheck c;
  c.finite("x_d", m.x_d, 3);
  c.finite("v_d", m.v_d, 3);
  if (m.has_orientation) {
    c.finite("orientation_d", m.orientation_d, 4);
    c.finite("omega_d", m.omega_d, 3);
  }
  if (m.has_acceleration) c.finite("a_d", m.a_d, 3);
  c.finite("energy_in", m.energy_in, 3);
  c.finite("energy_out", m.energy_out, 3);
  c.finite("energy_rot_in", m.energy_rot_in, 3);
  c.finite("energy_rot_out", m.energy_rot_out, 3);
  c.finite("base_velocity_robot", m.base_velocity_robot, 2);
  c.finite("base_yaw_rate", &m.base_yaw_rate, 1);
  if (!c.finiteSoFar()) return c.verdict();
  c.nonNegative("energy_in", m.energy_in, 3, limits.max_energy_j);
  c.nonNegative("energy_out", m.energy_out, 3, limits.max_energy_j);
  c.nonNegative("energy_rot_in", m.energy_rot_in, 3, limits.max_energy_j);
  c.nonNegative("energy_rot_out", m.energy_rot_out, 3, limits.max_energy_j);
  const std::int32_t frame = wireEnum(m.frame);
  c.require("frame", frame == tether_FRAME_WORLD || frame == tether_FRAME_ROBOT_YAW);
  c.norm("x_d", m.x_d, 3, limits.max_position_m);
  c.norm("v_d", m.v_d, 3, limits.max_velocity_mps);
  if (m.has_orientation) {
    c.unitQuaternion("orientation_d", m.orientation_d, limits.quaternion_norm_tolerance);
    c.norm("omega_d", m.omega_d, 3, limits.max_angular_velocity_radps);
  }
  if (m.has_acceleration) c.norm("a_d", m.a_d, 3, limits.max_acceleration_mps2);
  c.norm("base_velocity_robot", m.base_velocity_robot, 2, limits.max_base_speed_mps);
  c.norm("base_yaw_rate", &m.base_yaw_rate, 1, limits.max_base_yaw_rate_radps);
  return c.verdict();
}

std::optional<ContentError> decode(const tether_TeleopTarget& m, const TargetLimits& limits,
                                   TargetSample& out) {
  if (auto error = check(m, limits)) return error;
  decodeChecked(m, out);
  return std::nullopt;
}

void decodeChecked(const tether_TeleopTarget& m, TargetSample& out) {
  out.seq = m.seq;
  out.stamp_ns = m.stamp_ns;
  out.frame =
      wireEnum(m.frame) == tether_FRAME_ROBOT_YAW ? TargetFrame::kRobotYaw : TargetFrame::kWorld;
  out.clutch_engaged = m.clutch_engaged;
  out.x_d = Eigen::Map<const Eigen::Vector3d>(m.x_d);
  out.v_d = Eigen::Map<const Eigen::Vector3d>(m.v_d);
  out.has_orientation = m.has_orientation;
  out.orientation_d = Eigen::Quaterniond(m.orientation_d[0], m.orientation_d[1], m.orientation_d[2],
                                         m.orientation_d[3]);
  out.omega_d = Eigen::Map<const Eigen::Vector3d>(m.omega_d);
  out.has_acceleration = m.has_acceleration;
  out.a_d = Eigen::Map<const Eigen::Vector3d>(m.a_d);
  out.echo_wrench_seq = m.echo_wrench_seq;
  out.echo_wrench_stamp_ns = m.echo_wrench_stamp_ns;
  out.echo_wrench_received_ns = m.echo_wrench_received_ns;
  out.energy = energyPacketOf(m);
  out.walk_enabled = m.walk_enabled;
  out.base_velocity_robot = Eigen::Map<const Eigen::Vector2d>(m.base_velocity_robot);
  out.base_yaw_rate = m.base_yaw_rate;
}

void encode(const TargetSample& s, tether_TeleopTarget& out) {
  out.seq = s.seq;
  out.stamp_ns = s.stamp_ns;
  out.frame = s.frame == TargetFrame::kRobotYaw ? tether_FRAME_ROBOT_YAW : tether_FRAME_WORLD;
  out.clutch_engaged = s.clutch_engaged;
  put(s.x_d, out.x_d);
  put(s.v_d, out.v_d);
  out.has_orientation = s.has_orientation;
  out.orientation_d[0] = s.orientation_d.w();
  out.orientation_d[1] = s.orientation_d.x();
  out.orientation_d[2] = s.orientation_d.y();
  out.orientation_d[3] = s.orientation_d.z();
  put(s.omega_d, out.omega_d);
  out.has_acceleration = s.has_acceleration;
  put(s.a_d, out.a_d);
  out.echo_wrench_seq = s.echo_wrench_seq;
  out.echo_wrench_stamp_ns = s.echo_wrench_stamp_ns;
  out.echo_wrench_received_ns = s.echo_wrench_received_ns;
  putEnergyPacket(s.energy, out);
  out.walk_enabled = s.walk_enabled;
  out.base_velocity_robot[0] = s.base_velocity_robot.x();
  out.base_velocity_robot[1] = s.base_velocity_robot.y();
  out.base_yaw_rate = s.base_yaw_rate;
}

}  // namespace tether
