// robot_server_sim: robot_server with the Bullet simulator in its process (server.sim: inprocess,
// the default of deploy/robot.yaml), or over DDS like robot_server. Same options.
//
//   robot_server_sim                                   # deploy/robot.yaml, in-process simulator
//   robot_server_sim --robot arm_fixed_base --duration 20 --record out/robot.csv
//   robot_server_sim --urdf my_robot.urdf --profile my_robot.profile.yaml

#include <filesystem>

#include "robot_server/daemon/daemon.hpp"
#include "sim_robot/inprocess_robot.hpp"
#include "sim_robot/sim_config.hpp"

namespace tether {
namespace {

/// The server's robot in the scene of server.sim_config, whatever robot sim_config names.
InProcessRobotHandle inProcessRobot(const ServerSettings& settings, Clock& clock) {
  auto sim = std::make_unique<InProcessRobot>(loadSimSettings(projectFile(settings.sim_config)),
                                              *settings.robot, clock);
  InProcessRobot* raw = sim.get();
  InProcessRobotHandle handle;
  handle.robot = std::move(sim);
  handle.start = [raw] {
    raw->start();
  };
  handle.stop = [raw] {
    raw->stop();
  };
  return handle;
}

}  // namespace
}  // namespace tether

int main(int argc, char** argv) {
  return tether::daemonMain(
      argc, argv, "robot_server_sim: the robot_server daemon with the in-process simulator",
      tether::inProcessRobot);
}
