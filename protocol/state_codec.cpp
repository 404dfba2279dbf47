#include "protocol/state_codec.hpp"

#include <algorithm>

#include "common/rotations.hpp"

namespace tether {
namespace {

void checkPose(ContentCheck& c, const tether_Pose& pose, double max_position, double tolerance) {
  c.finite("base_pose_world.position", pose.position, 3);
  c.finite("base_pose_world.orientation", pose.orientation, 4);
  if (!c.finiteSoFar()) return;
  c.norm("base_pose_world.position", pose.position, 3, max_position);
  c.unitQuaternion("base_pose_world.orientation", pose.orientation, tolerance);
}

std::size_t usedJoints(ContentCheck& c, std::uint32_t num_joints) {
  c.require("num_joints", num_joints <= tether_MAX_JOINTS);
  return num_joints <= tether_MAX_JOINTS ? num_joints : 0;
}

/// The joint command's checks on its five arrays of n entries.
std::optional<ContentError> checkCommand(ContentCheck& c, std::size_t n, const double* tau_ff,
                                         const double* q_ref, const double* dq_ref,
                                         const double* kp, const double* kd,
                                         const JointCommandLimits& limits) {
  c.finite("tau_ff", tau_ff, n);
  c.finite("q_ref", q_ref, n);
  c.finite("dq_ref", dq_ref, n);
  c.finite("kp", kp, n);
  c.finite("kd", kd, n);
  if (!c.finiteSoFar()) return c.verdict();
  c.each("tau_ff", tau_ff, n, limits.max_abs_torque_nm);
  c.each("q_ref", q_ref, n, limits.max_abs_position);
  c.each("dq_ref", dq_ref, n, limits.max_abs_velocity);
  c.each("kp", kp, n, limits.max_gain);
  c.each("kd", kd, n, limits.max_gain);
  for (std::size_t i = 0; i < n; ++i) {
    c.require("kp", kp[i] >= 0.0);
    c.require("kd", kd[i] >= 0.0);
  }
  return c.verdict();
}

void copyIn(const double* from, int n, JointVector& to) {
  to.resize(n);
  std::copy(from, from + n, to.data());
}

void copyOut(const JointVector& from, double* to) {
  std::copy(from.data(), from.data() + from.size(), to);
}

int joints(std::uint32_t num_joints) {
  return static_cast<int>(std::min<std::uint32_t>(num_joints, tether_MAX_JOINTS));
}

}  // namespace

// ---- RobotState ----

std::optional<ContentError> check(const tether_RobotState& m, const RobotStateLimits& limits) {
  ContentCheck c;
  const std::size_t n = usedJoints(c, m.num_joints);
  c.finite("q", m.q, n);
  c.finite("dq", m.dq, n);
  c.finite("tau", m.tau, n);
  c.finite("base_twist_world", m.base_twist_world, 6);
  c.finite("ft_force_world", m.ft_force_world, 3);
  c.finite("ft_torque_world", m.ft_torque_world, 3);
  checkPose(c, m.base_pose_world, 1e6, 1e-3);
  if (!c.finiteSoFar()) return c.verdict();
  c.each("q", m.q, n, limits.max_abs_position);
  c.each("dq", m.dq, n, limits.max_abs_velocity);
  c.each("tau", m.tau, n, limits.max_abs_torque_nm);
  return c.verdict();
}

std::optional<ContentError> decode(const tether_RobotState& m, const RobotStateLimits& limits,
                                   RobotStateSample& out) {
  if (auto error = check(m, limits)) return error;
  decodeChecked(m, out);
  return std::nullopt;
}

void decodeChecked(const tether_RobotState& m, RobotStateSample& out) {
  const int n = joints(m.num_joints);
  out.seq = m.seq;
  out.stamp_ns = m.stamp_ns;
  copyIn(m.q, n, out.q);
  copyIn(m.dq, n, out.dq);
  copyIn(m.tau, n, out.tau);
  const tether_Pose& pose = m.base_pose_world;
  out.base_position = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  out.base_orientation = Eigen::Quaterniond(pose.orientation[0], pose.orientation[1],
                                            pose.orientation[2], pose.orientation[3]);
  out.base_linear_velocity = Eigen::Map<const Eigen::Vector3d>(m.base_twist_world);
  out.base_angular_velocity = Eigen::Map<const Eigen::Vector3d>(m.base_twist_world + 3);
  for (int k = 0; k < kMaxContacts; ++k) out.contact[k] = m.contact[k];
  out.ft_force = Eigen::Map<const Eigen::Vector3d>(m.ft_force_world);
  out.ft_torque = Eigen::Map<const Eigen::Vector3d>(m.ft_torque_world);
}

void encode(const RobotStateSample& s, tether_RobotState& out) {
  out.seq = s.seq;
  out.stamp_ns = s.stamp_ns;
  out.num_joints = static_cast<std::uint32_t>(s.numJoints());
  copyOut(s.q, out.q);
  copyOut(s.dq, out.dq);
  copyOut(s.tau, out.tau);
  for (int i = 0; i < 3; ++i) {
    out.base_pose_world.position[i] = s.base_position(i);
    out.base_twist_world[i] = s.base_linear_velocity(i);
    out.base_twist_world[3 + i] = s.base_angular_velocity(i);
    out.ft_force_world[i] = s.ft_force(i);
    out.ft_torque_world[i] = s.ft_torque(i);
  }
  out.base_pose_world.orientation[0] = s.base_orientation.w();
  out.base_pose_world.orientation[1] = s.base_orientation.x();
  out.base_pose_world.orientation[2] = s.base_orientation.y();
  out.base_pose_world.orientation[3] = s.base_orientation.z();
  for (int k = 0; k < kMaxContacts; ++k) out.contact[k] = s.contact[k];
}

// ---- JointCommand ----

std::optional<ContentError> check(const tether_JointCommand& m, const JointCommandLimits& limits) {
  ContentCheck c;
  const std::size_t n = usedJoints(c, m.num_joints);
  return checkCommand(c, n, m.tau_ff, m.q_ref, m.dq_ref, m.kp, m.kd, limits);
}

std::optional<ContentError> check(const JointCommandSample& s, const JointCommandLimits& limits) {
  ContentCheck c;
  const auto n = static_cast<std::size_t>(s.numJoints());
  const bool sized = s.q_ref.size() == s.tau_ff.size() && s.dq_ref.size() == s.tau_ff.size() &&
                     s.kp.size() == s.tau_ff.size() && s.kd.size() == s.tau_ff.size();
  c.require("num_joints", sized);
  if (!sized) return c.verdict();
  return checkCommand(c, n, s.tau_ff.data(), s.q_ref.data(), s.dq_ref.data(), s.kp.data(),
                      s.kd.data(), limits);
}

std::optional<ContentError> decode(const tether_JointCommand& m, const JointCommandLimits& limits,
                                   JointCommandSample& out) {
  if (auto error = check(m, limits)) return error;
  decodeChecked(m, out);
  return std::nullopt;
}

void decodeChecked(const tether_JointCommand& m, JointCommandSample& out) {
  const int n = joints(m.num_joints);
  out.seq = m.seq;
  out.stamp_ns = m.stamp_ns;
  copyIn(m.tau_ff, n, out.tau_ff);
  copyIn(m.q_ref, n, out.q_ref);
  copyIn(m.dq_ref, n, out.dq_ref);
  copyIn(m.kp, n, out.kp);
  copyIn(m.kd, n, out.kd);
}

void encode(const JointCommandSample& c, tether_JointCommand& out) {
  out.seq = c.seq;
  out.stamp_ns = c.stamp_ns;
  out.num_joints = static_cast<std::uint32_t>(c.numJoints());
  copyOut(c.tau_ff, out.tau_ff);
  copyOut(c.q_ref, out.q_ref);
  copyOut(c.dq_ref, out.dq_ref);
  copyOut(c.kp, out.kp);
  copyOut(c.kd, out.kd);
}

// ---- the model's coordinates ----

BaseCoordinates floatingBaseCoordinates(const Eigen::Vector3d& position,
                                        const Eigen::Matrix3d& rotation) {
  BaseCoordinates q;
  q.head<3>() = position;
  q.tail<3>() = rotationToEulerZyx<double>(rotation);
  return q;
}

BaseCoordinates floatingBaseCoordinates(const Eigen::Vector3d& position,
                                        const Eigen::Quaterniond& orientation) {
  return floatingBaseCoordinates(position, orientation.normalized().toRotationMatrix());
}

double unwrapYaw(double yaw, double previous) {
  return previous + wrapAngle(yaw - previous);
}

void modelConfiguration(const RobotStateSample& s, int num_base_dofs,
                        Eigen::Ref<Eigen::VectorXd> q) {
  if (num_base_dofs == 6)
    q.head<6>() = floatingBaseCoordinates(s.base_position, s.base_orientation);
  const int nj = static_cast<int>(q.size()) - num_base_dofs;
  eigen_assert(nj <= s.numJoints());
  q.tail(nj) = s.q.head(nj);
}

void modelVelocity(const RobotStateSample& s, int num_base_dofs,
                   const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> v) {
  if (num_base_dofs == 6) {
    const Eigen::Vector3d euler = q.segment<3>(3);
    v.head<3>() = s.base_linear_velocity;
    v.segment<3>(3) = angularVelocityWorldToEulerZyxRates<double>(euler) * s.base_angular_velocity;
  }
  const int nj = static_cast<int>(v.size()) - num_base_dofs;
  eigen_assert(nj <= s.numJoints());
  v.tail(nj) = s.dq.head(nj);
}

}  // namespace tether
