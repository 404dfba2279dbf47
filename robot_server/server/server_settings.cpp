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
  s.mpc_latency_s =
      server.getOr<double>("mpc_latency_s", s.mpc_latency_s, nonNegative, "must be >= 0");
  s.ft_sensor_link = server.getOr<std::string>("ft_sensor_link", s.ft_sensor_link);
  readValidated(root.childOr("wbc"), WbcSettings::table(), s.wbc);
  const ConfigNode safety = root.childOr("safety");
  readValidated(safety, SafetySettings::table(), s.safety);
  if (safety.has("stop")) {
    const std::string name = safety.get<std::string>("stop");
    try {
      s.safety.stop = parseStopBehaviour(name);
    } catch (const std::invalid_argument& e) {
      safety.fail("stop", e.what());
    }
  }
  const ConfigNode passivity = root.childOr("passivity");
  s.passivity = readPassivityLayer(passivity);
  s.two_port = readTwoPortSettings(passivity, TwoPortEnd::kRobot, s.two_port);
  s.security = readSecurityOptions(root.childOr("security"), "robot_server");
  s.network = readDdsNetwork(root.childOr("network"));
  return s;
}

ServerSettings loadServerSettings(const std::string& path) {
  const ConfigFile file = ConfigFile::load(path);
  ServerSettings s = readServerSettings(file.root());
  file.finish();
  return s;
}

}  // namespace tether
