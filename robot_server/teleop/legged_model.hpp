#pragma once
// The legged manipulator's target-augmented teleoperation problem on the kinematic-centroidal
// model: the gait schedule of the settings (standing by default: all four feet in contact; or a
// trot), stance feet at zero velocity inside friction cones, swing feet at zero force with their
// normal velocity tracking the swing height profile, end-effector position against x_d, fixed
// orientation (or the augmented orientation target, task.augment.orientation), input
// regularization around the gravity-compensating forces, soft nominal posture, joint limits, and
// arm self-collision against the cage and the base.

#include <memory>

#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/centroidal_model.hpp"
#include "robot_server/teleop/gait.hpp"
#include "robot_server/teleop/legged_constraints.hpp"

namespace tether {

struct LeggedOcp {
  TeleopOcp ocp;  // q_offset = 6
  CentroidalModelInfo info;
  std::shared_ptr<const SelfCollisionConstraint> self_collision;
  std::shared_ptr<const GaitSchedule> gait_schedule;  // never null after buildLeggedOcp

  /// The contact schedule the problem's terms follow (absolute time, feet LF, LH, RF, RH).
  const GaitSchedule& gait() const { return *gait_schedule; }
};

/// Contact forces (f_c1..f_c4, vertical) that hold the robot still at configuration q: sum = -m g,
/// no torque about the CoM, least norm.
Vector gravityCompensatingForces(const CentroidalModelInfo& info, ConstVectorRef q);

/// Feet LF_FOOT, LH_FOOT, RF_FOOT, RH_FOOT in that order of the force blocks.
LeggedOcp buildLeggedOcp(const LeggedTaskSettings& settings, ControllerMode mode);

}  // namespace tether
