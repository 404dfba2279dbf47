#pragma once
// A legged robot's target-augmented teleoperation problem on the kinematic-centroidal model, for
// the feet, end effector and self-collision bodies of its profile: the gait schedule of the
// settings (standing by default: every foot in contact; or a trot of the profile's gait groups),
// stance feet at zero velocity inside friction cones, swing feet at zero force with their normal
// velocity tracking the swing height profile, end-effector position against x_d, fixed
// orientation (or the augmented orientation target, task.augment.orientation), input
// regularization around the gravity-compensating forces, soft nominal posture, joint limits, and
// the arm's spheres against the obstacles fixed to the base.

#include <memory>
#include <string>
#include <vector>

#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/centroidal_model.hpp"
#include "robot_server/teleop/gait.hpp"
#include "robot_server/teleop/legged_constraints.hpp"
#include "robot_server/teleop/walk_plan.hpp"

namespace tether {

struct LeggedOcp {
  TeleopOcp ocp;  // q_offset = 6
  CentroidalModelInfo info;
  std::shared_ptr<const SelfCollisionConstraint> self_collision;  // null: no spheres/obstacles
  std::shared_ptr<const GaitSchedule> gait_schedule;              // never null after buildLeggedOcp
  /// Walking (walk.enabled): the plan its contact schedule, base and swing terms follow, published
  /// by the server's BaseFollower; null otherwise.
  std::shared_ptr<WalkPlanBoard> walk;
  /// What the problem set differently from the settings for this robot, one line each (the server
  /// logs them): with the body the end effector, the contact force weight and the joint limits.
  std::vector<std::string> adaptations;

  /// The contact schedule the problem's terms follow (absolute time, the profile's feet).
  const GaitSchedule& gait() const { return *gait_schedule; }
};

/// Contact forces (f_c1..f_cn, vertical) that hold the robot still at configuration q: sum = -m g,
/// no torque about the CoM, least norm.
Vector gravityCompensatingForces(const CentroidalModelInfo& info, ConstVectorRef q);

/// The problem of a floating-base robot, its feet in the profile's order of the force blocks;
/// throws std::invalid_argument for a fixed base. With walk.enabled, the walk plan's terms: the
/// base on its reference instead of the nominal (x, y, yaw) and momentum, the gait and the swing
/// feet's paths from the plan.
LeggedOcp buildLeggedOcp(const RobotSetup& robot, const LeggedTaskSettings& settings,
                         ControllerMode mode, const WalkSettings& walk = {});

/// The walk plan's robot: the trot of settings.gait, the nominal feet and end effector in F_r.
WalkModel makeWalkModel(const RobotSetup& robot, const CentroidalModelInfo& info,
                        const LeggedTaskSettings& settings, const WalkSettings& walk);

}  // namespace tether
