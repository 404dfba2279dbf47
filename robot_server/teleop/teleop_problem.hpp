#pragma once
// The problem the MPC solves for a robot setup: the legged one (its feet and gait) for a floating
// base, the arm's for a fixed base.

#include <optional>

#include "common/model/robot_setup.hpp"
#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_ocp.hpp"
#include "robot_server/teleop/teleop_settings.hpp"

namespace tether {

class TeleopProblem {
 public:
  /// buildLeggedOcp or buildArmOcp with settings.legged or settings.arm in settings.mpc.mode; walk:
  /// the legged robot's (a fixed base refuses walk.enabled).
  TeleopProblem(const RobotSetup& robot, const TeleopSettings& settings,
                const WalkSettings& walk = {});

  const TeleopOcp& ocp() const { return legged_ ? legged_->ocp : *arm_; }
  /// The legged problem; nullptr for a fixed base.
  const LeggedOcp* legged() const { return legged_ ? &*legged_ : nullptr; }

 private:
  std::optional<TeleopOcp> arm_;
  std::optional<LeggedOcp> legged_;
};

}  // namespace tether
