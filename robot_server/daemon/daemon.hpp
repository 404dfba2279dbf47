#pragma once
// The robot_server daemon: the server in real time with its DDS link, the WBC thread, status,
// console, reports and shutdown, around a robot that the composition provides (robot_server:
// over DDS only; robot_server_sim: the in-process simulator too).

#include <functional>
#include <memory>
#include <string>

#include "common/clock.hpp"
#include "common/deploy_files.hpp"
#include "protocol/dds_network_cli.hpp"
#include "protocol/impairment_cli.hpp"
#include "protocol/robot_interface.hpp"
#include "protocol/security_cli.hpp"
#include "robot_server/server/server_settings.hpp"

namespace tether {

struct DaemonOptions {
  std::string config = deployFile("robot.yaml");
  std::string mode;
  std::string robot;    // a robot of deploy/robots by name
  std::string urdf;     // any robot: its URDF ...
  std::string profile;  // ... and its profile (default: <urdf stem>.profile.yaml beside it)
  std::string sim;
  std::string robot_name;
  int domain = -1;
  double duration_s = 0.0;  // 0: until a signal
  double hold_on_exit_s = 0.5;
  std::string record;
  std::string log_level = "info";
  ImpairmentOptions impair;
  SecurityCli security;
  DdsNetworkCli network;
};

/// The robot in this process (the simulator), started and stopped with the daemon.
struct InProcessRobotHandle {
  std::unique_ptr<RobotInterface> robot;
  std::function<void()> start, stop;
};
/// Makes the in-process robot for the settings; empty in a composition without one.
using InProcessRobotFactory = std::function<InProcessRobotHandle(const ServerSettings&, Clock&)>;

/// Runs until SIGINT/SIGTERM or the duration; returns the exit code. Throws on bad settings.
int runDaemon(const DaemonOptions& options, const InProcessRobotFactory& in_process);

/// The command line of every robot_server composition, and main's error handling around
/// runDaemon.
int daemonMain(int argc, char** argv, const char* description,
               const InProcessRobotFactory& in_process);

}  // namespace tether
