#include "robot_server/teleop/teleop_problem.hpp"

namespace tether {

TeleopProblem::TeleopProblem(const RobotSetup& robot, const TeleopSettings& settings) {
  if (robot.floating()) {
    legged_ = buildLeggedOcp(robot, settings.legged, settings.mpc.mode);
  } else {
    arm_ = buildArmOcp(robot, settings.arm, settings.mpc.mode);
  }
}

}  // namespace tether
