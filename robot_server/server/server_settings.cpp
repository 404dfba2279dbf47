#include "robot_server/server/server_settings.hpp"

#include <stdexcept>

namespace tether {

RobotKind parseRobotKind(const std::string& name) {
  if (name == "quadruped_manipulator") return RobotKind::kQuadrupedManipulator;
  if (name == "arm_fixed_base") return RobotKind::kArmFixedBase;
  throw std::invalid_argument("must be one of quadruped_manipulator, arm_fixed_base (got '" + name +
                              "')");
}

RobotLink parseRobotLink(const std::string& name) {
  if (name == "inprocess") return RobotLink::kInProcess;
  if (name == "dds") return RobotLink::kDds;
  throw std::invalid_argument("must be one of inprocess, dds (got '" + name + "')");
}

namespace {

double readPositive(const ConfigNode& node, const char* key, double fallback) {
  return node.getOr<double>(key, fallback, positive, "must be > 0");
}

double readNonNegative(const ConfigNode& node, const char* key, double fallback) {
  return node.getOr<double>(key, fallback, nonNegative, "must be >= 0");
}

WbcSettings readWbc(const ConfigNode& node) {
  WbcSettings s;
  s.rate_hz = node.getOr<double>(
      "rate_hz", s.rate_hz, [](double v) { return v >= 50.0 && v <= 1000.0; },
      "must be within [50, 1000] Hz");
  s.base_kp = readNonNegative(node, "base_kp", s.base_kp);
  s.base_kd = readNonNegative(node, "base_kd", s.base_kd);
  s.joint_kp = readNonNegative(node, "joint_kp", s.joint_kp);
  s.joint_kd = readNonNegative(node, "joint_kd", s.joint_kd);
  s.ee_kp = readNonNegative(node, "ee_kp", s.ee_kp);
  s.ee_kd = readNonNegative(node, "ee_kd", s.ee_kd);
  s.swing_kp = readNonNegative(node, "swing_kp", s.swing_kp);
  s.swing_kd = readNonNegative(node, "swing_kd", s.swing_kd);
  s.base_weight = readNonNegative(node, "base_weight", s.base_weight);
  s.joint_weight = readNonNegative(node, "joint_weight", s.joint_weight);
  s.ee_weight = readNonNegative(node, "ee_weight", s.ee_weight);
  s.swing_weight = readNonNegative(node, "swing_weight", s.swing_weight);
  s.force_weight = readNonNegative(node, "force_weight", s.force_weight);
  s.regularization = readPositive(node, "regularization", s.regularization);
  s.min_normal_force = readNonNegative(node, "min_normal_force", s.min_normal_force);
  s.torque_limit_fraction = node.getOr<double>(
      "torque_limit_fraction", s.torque_limit_fraction, [](double v) { return v > 0 && v <= 1; },
      "must be within (0, 1]");
  s.drive_kp_per_effort = readNonNegative(node, "drive_kp_per_effort", s.drive_kp_per_effort);
  s.drive_kd_per_effort = readNonNegative(node, "drive_kd_per_effort", s.drive_kd_per_effort);
  s.drive_rate_hz = readPositive(node, "drive_rate_hz", s.drive_rate_hz);
  s.damping_kd_per_effort = readNonNegative(node, "damping_kd_per_effort", s.damping_kd_per_effort);
  s.qp_max_iterations = node.getOr<int>(
      "qp_max_iterations", s.qp_max_iterations, [](int v) { return v >= 1; }, "must be >= 1");
  s.stance_foot_kd = readNonNegative(node, "stance_foot_kd", s.stance_foot_kd);
  s.external_wrench = node.getOr<bool>("external_wrench", s.external_wrench);
  s.external_wrench_cutoff_hz =
      readPositive(node, "external_wrench_cutoff_hz", s.external_wrench_cutoff_hz);
  s.external_force_limit = readNonNegative(node, "external_force_limit", s.external_force_limit);
  s.external_torque_limit = readNonNegative(node, "external_torque_limit", s.external_torque_limit);
  return s;
}

SafetySettings readSafety(const ConfigNode& node) {
  SafetySettings s;
  s.target_deadline_s = readPositive(node, "target_deadline_s", s.target_deadline_s);
  s.hold_decay_s = readNonNegative(node, "hold_decay_s", s.hold_decay_s);
  s.resume_blend_s = readNonNegative(node, "resume_blend_s", s.resume_blend_s);
  s.max_target_speed = readPositive(node, "max_target_speed", s.max_target_speed);
  s.workspace_min_robot = node.getOr<Eigen::Vector3d>("workspace_min_robot", s.workspace_min_robot);
  s.workspace_max_robot = node.getOr<Eigen::Vector3d>("workspace_max_robot", s.workspace_max_robot);
  if ((s.workspace_min_robot.array() >= s.workspace_max_robot.array()).any()) {
    node.fail("workspace_max_robot", "must exceed workspace_min_robot component-wise");
  }
  s.state_timeout_s = readPositive(node, "state_timeout_s", s.state_timeout_s);
  s.log_interval_s = readPositive(node, "log_interval_s", s.log_interval_s);
  return s;
}

}  // namespace

ServerSettings readServerSettings(const ConfigNode& root) {
  ServerSettings s;
  s.teleop = readTeleopSettings(root);
  const ConfigNode server = root.childOr("server");
  if (server.has("robot")) {
    const std::string name = server.get<std::string>("robot");
    try {
      s.robot = parseRobotKind(name);
    } catch (const std::invalid_argument& e) {
      server.fail("robot", e.what());
    }
  }
  s.robot_name = server.getOr<std::string>("robot_name", s.robot_name);
  s.domain = server.getOr<int>(
      "domain", s.domain, [](int v) { return v >= 0 && v <= 232; }, "must be within [0, 232]");
  if (server.has("sim")) {
    const std::string name = server.get<std::string>("sim");
    try {
      s.sim = parseRobotLink(name);
    } catch (const std::invalid_argument& e) {
      server.fail("sim", e.what());
    }
  }
  s.sim_config = server.getOr<std::string>("sim_config", s.sim_config);
  s.status_rate_hz = server.getOr<double>(
      "status_rate_hz", s.status_rate_hz, [](double v) { return v >= 1.0 && v <= 100.0; },
      "must be within [1, 100] Hz");
  s.mpc_latency_s = readNonNegative(server, "mpc_latency_s", s.mpc_latency_s);
  s.ft_sensor_link = server.getOr<std::string>("ft_sensor_link", s.ft_sensor_link);
  s.wbc = readWbc(root.childOr("wbc"));
  s.wbc.friction_coefficient = s.teleop.legged.friction_coefficient;
  s.safety = readSafety(root.childOr("safety"));
  s.security = readSecurityOptions(root.childOr("security"), "robot_server");
  return s;
}

ServerSettings loadServerSettings(const std::string& path) {
  const ConfigFile file = ConfigFile::load(path);
  ServerSettings s = readServerSettings(file.root());
  file.finish();
  return s;
}

}  // namespace tether
