#include "operator_station/link/wire_samples.hpp"

#include <Eigen/Geometry>

namespace tether {

void toWire(const TargetCommand& target, tether_TeleopTarget& out) {
  out = tether_TeleopTarget{};
  out.seq = target.seq;
  out.stamp_ns = target.stamp_ns;
  out.frame = tether_FRAME_WORLD;
  out.clutch_engaged = target.clutch_engaged;
  for (int i = 0; i < 3; ++i) {
    out.x_d[i] = target.x_d_world(i);
    out.v_d[i] = target.v_d_world(i);
  }
  out.has_orientation = target.has_orientation;
  const Eigen::Quaterniond& q = target.orientation_d_world;
  out.orientation_d[0] = target.has_orientation ? q.w() : 1.0;
  if (target.has_orientation) {
    out.orientation_d[1] = q.x();
    out.orientation_d[2] = q.y();
    out.orientation_d[3] = q.z();
    for (int i = 0; i < 3; ++i) out.omega_d[i] = target.omega_d_world(i);
  }
  out.has_acceleration = target.has_acceleration;
  if (target.has_acceleration) {
    for (int i = 0; i < 3; ++i) out.a_d[i] = target.a_d_world(i);
  }
  putEnergyPacket(target.energy, out);
  out.walk_enabled = target.walk_enabled;
  out.base_velocity_robot[0] = target.base_velocity_robot.x();
  out.base_velocity_robot[1] = target.base_velocity_robot.y();
  out.base_yaw_rate = target.base_yaw_rate;
}

WrenchSample wrenchSampleFromWire(const tether_WrenchFeedback& m, TimeNs received) {
  WrenchSample out;
  out.seq = m.seq;
  out.stamp_ns = m.stamp_ns;
  out.received_ns = received;
  out.force_world = Eigen::Vector3d(m.force_world[0], m.force_world[1], m.force_world[2]);
  out.torque_world = Eigen::Vector3d(m.torque_world[0], m.torque_world[1], m.torque_world[2]);
  out.applied_target_seq = m.applied_target_seq;
  out.applied_target_stamp_ns = m.applied_target_stamp_ns;
  out.energy = energyPacketOf(m);
  out.target_drift = Eigen::Vector3d(m.target_drift[0], m.target_drift[1], m.target_drift[2]);
  out.robot_walks = m.walk_enabled;
  return out;
}

RobotPoseSample robotPoseFromWire(const tether_RobotStatus& m, TimeNs received) {
  RobotPoseSample out;
  const auto& base = m.base_pose_world;
  const Eigen::Quaterniond q(base.orientation[0], base.orientation[1], base.orientation[2],
                             base.orientation[3]);
  out.seq = m.seq;
  out.received_ns = received;
  out.base_world.rotation = q.normalized().toRotationMatrix();
  out.base_world.translation =
      Eigen::Vector3d(base.position[0], base.position[1], base.position[2]);
  out.ee_world = Eigen::Vector3d(m.ee_pose_world.position[0], m.ee_pose_world.position[1],
                                 m.ee_pose_world.position[2]);
  const auto& ee = m.ee_pose_world.orientation;
  const Eigen::Quaterniond q_ee(ee[0], ee[1], ee[2], ee[3]);
  out.ee_rotation_world = q_ee.normalized().toRotationMatrix();
  out.running = m.mode == tether_ROBOT_MODE_RUNNING;
  return out;
}

void toWire(const RenderedForce& r, tether_OperatorRendered& out) {
  out.seq = r.seq;
  out.stamp_ns = r.stamp_ns;
  for (int i = 0; i < 3; ++i) {
    out.force_world[i] = r.force_world(i);
    out.measured_force_world[i] = r.measured_force_world(i);
    out.passivity_cut_world[i] = r.passivity_cut_world(i);
    out.torque_world[i] = r.torque_world(i);
    out.measured_torque_world[i] = r.measured_torque_world(i);
    out.passivity_torque_cut_world[i] = r.passivity_torque_cut_world(i);
  }
  out.wrench_seq = r.wrench_seq;
  out.clutch_engaged = r.clutch_engaged;
  out.deadman_held = r.deadman_held;
}

}  // namespace tether
