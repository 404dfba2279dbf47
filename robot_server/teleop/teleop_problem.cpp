#include "robot_server/teleop/teleop_problem.hpp"

#include <stdexcept>

namespace tether {

TeleopProblem::TeleopProblem(const RobotSetup& robot, const TeleopSettings& settings,
                             const WalkSettings& walk) {
  if (robot.floating()) {
    legged_ = buildLeggedOcp(robot, settings.legged, settings.mpc.mode, walk);
  } else {
    if (walk.enabled) {
      throw std::invalid_argument("teleop: walk.enabled: " + robot.profile().urdf_path +
                                  " has a fixed base, it cannot walk");
    }
    arm_ = buildArmOcp(robot, settings.arm, settings.mpc.mode);
  }
}

}  // namespace tether
