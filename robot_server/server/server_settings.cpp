#include "robot_server/server/server_settings.hpp"

#include <stdexcept>

namespace tether {

std::string shippedRobotUrdf(const std::string& name) {
  return "deploy/robots/" + name + ".urdf";
}

void ServerSettings::selectRobot(const std::string& urdf, const std::string& profile) {
  robot = std::make_shared<const RobotSetup>(loadRobotSetup(urdf, profile));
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
    server.fail("robot",
                "is gone: name the robot by server.urdf (and server.profile), e.g. urdf: " +
                    shippedRobotUrdf(server.get<std::string>("robot")));
  }
  const std::string urdf = server.getOr<std::string>(
      "urdf", shippedRobotUrdf("quadruped_manipulator"),
      [](const std::string& v) { return !v.empty(); }, "must name a URDF file");
  const std::string profile = server.getOr<std::string>("profile", "");
  try {
    s.selectRobot(urdf, profile);
  } catch (const ProfileError& e) {
    server.fail(server.has("profile") ? "profile" : "urdf", e.what());
  } catch (const UrdfError& e) {
    server.fail("urdf", e.what());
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
  s.observed_rate_hz = server.getOr<double>(
      "observed_rate_hz", s.observed_rate_hz, [](double v) { return v >= 0.0 && v <= 200.0; },
      "must be within [0, 200] Hz (0: not published)");
  s.mpc_latency_s =
      server.getOr<double>("mpc_latency_s", s.mpc_latency_s, nonNegative, "must be >= 0");
  if (server.has("ft_sensor_link")) {
    server.fail("ft_sensor_link", "moved to the robot profile (ft_sensor)");
  }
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
  const ConfigNode walk = root.childOr("walk");
  s.walk = readWalkSettings(walk);
  if (s.walk.enabled && !s.robot->floating()) {
    walk.fail("enabled", "a fixed-base robot cannot walk (" + s.urdf() + ")");
  }
  return s;
}

ServerSettings loadServerSettings(const std::string& path) {
  const ConfigFile file = ConfigFile::load(path);
  ServerSettings s = readServerSettings(file.root());
  file.finish();
  return s;
}

}  // namespace tether
