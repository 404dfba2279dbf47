#include "robot_server/teleop/legged_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "robot_server/ocp/target_augmentation.hpp"
#include "robot_server/teleop/end_effector_costs.hpp"
#include "robot_server/teleop/walk_terms.hpp"

namespace tether {

Vector gravityCompensatingForces(const CentroidalModelInfo& info, ConstVectorRef q) {
  const RobotModel& model = info.model->model();
  RobotData data(model);
  const Eigen::Vector3d com = centerOfMass(model, data, q);
  updateFramePlacements(model, data);
  // Rows: sum f_z = m |g|, torque x: sum (p - c)_y f_z = 0, torque y: sum (p - c)_x f_z = 0.
  Eigen::Matrix3Xd M(3, info.num_feet);
  for (int i = 0; i < info.num_feet; ++i) {
    const Eigen::Vector3d r = data.frame_placement[info.foot_frames[i]].translation - com;
    M.col(i) << 1.0, r.y(), r.x();
  }
  const Eigen::Vector3d b(-info.mass * model.gravity_world.z(), 0.0, 0.0);
  // Two feet span a line: M M' is singular, the least-norm solution comes from the pseudo-inverse.
  const Eigen::VectorXd f_z =
      info.num_feet >= 3 ? Eigen::VectorXd(M.transpose() * (M * M.transpose()).ldlt().solve(b))
                         : Eigen::VectorXd(M.completeOrthogonalDecomposition().solve(b));
  Vector u = Vector::Zero(info.inputDim());
  for (int i = 0; i < info.num_feet; ++i) u(3 * i + 2) = f_z(i);
  return u;
}

namespace {

/// What the add* steps share while one legged problem is built.
struct LeggedBuild {
  LeggedBuild(const RobotProfile& robot_profile, const LeggedTaskSettings& task_settings,
              LeggedOcp& built)
      : robot(robot_profile),
        settings(task_settings),
        out(built),
        model(built.ocp.model->model()),
        info(built.info),
        problem(*built.ocp.problem),
        nominal(model) {
    nominal.update(model.nominal_configuration);
  }
  const RobotProfile& robot;
  const LeggedTaskSettings& settings;
  LeggedOcp& out;
  const RobotModel& model;
  const CentroidalModelInfo& info;
  OptimalControlProblem& problem;
  KinematicsCache nominal;  // frame placements in the nominal pose
};

/// The centroidal model of the robot and the problem's nominal state and input.
void setUpCentroidalModel(const RobotSetup& robot, TeleopOcp& ocp, CentroidalModelInfo& info) {
  ocp.model = std::make_shared<SharedRobotModel>(robot.model());
  const RobotModel& model = ocp.model->model();
  std::vector<std::string> contacts;  // the feet's contact frames (RobotSetup::footFrames)
  for (const int frame : robot.footFrames()) {
    contacts.push_back(model.frames[static_cast<std::size_t>(frame)].name);
  }
  info = CentroidalModelInfo::create(ocp.model, contacts);
  ocp.ee_frame = robot.eeFrame();
  ocp.q_offset = 6;
  ocp.x_nominal = Vector::Zero(info.stateDim());
  ocp.x_nominal.tail(model.nq) = model.nominal_configuration;
  ocp.u_nominal = gravityCompensatingForces(info, model.nominal_configuration);
}

/// The target-augmented system on the centroidal dynamics, and the problem with no terms yet.
void makeAugmentedProblem(const CentroidalModelInfo& info, const EndEffectorTaskSettings& task,
                          ControllerMode mode, TeleopOcp& ocp) {
  auto base = std::make_shared<DiscretizedSystem>(std::make_shared<CentroidalSystem>(info),
                                                  Integrator::kExplicitEuler);
  auto system =
      std::make_shared<TargetAugmentedSystem>(base, 3, targetPredictionFor(mode), task.augment);
  ocp.layout = system->layout();
  ocp.problem = std::make_shared<OptimalControlProblem>(system);
  ocp.problem->setSharedDataFactory(RobotWorkspace::factory(info));
}

/// "ee_position" against x_d and "ee_orientation" about the nominal pose's orientation.
void addEndEffectorCosts(LeggedBuild& b) {
  TeleopOcp& ocp = b.out.ocp;
  const EndEffectorTaskSettings& task = b.settings.task;
  const FrameInState ee{ocp.model, ocp.ee_frame, 6};
  addEndEffectorPositionCost(b.problem, ocp, ee, task);
  ocp.ee_rotation_ref = b.nominal.placement(ocp.ee_frame).rotation;
  addEndEffectorOrientationCost(b.problem, ocp, ee, task.ee_orientation_weight);
}

/// An end effector on the base: no arm, the operator moves the body on its planted legs.
bool eeOnBase(const LeggedBuild& b) {
  return b.model.frames[static_cast<std::size_t>(b.out.ocp.ee_frame)].body ==
         b.model.frames[static_cast<std::size_t>(b.model.frameIndex(b.robot.base_link))].body;
}

/// The soft nominal posture's weights on the state: momentum, base position and orientation, and
/// the joints.
Vector postureWeights(const LeggedBuild& b) {
  const int nj = b.info.num_joints;
  Vector q_diag = Vector::Zero(b.out.ocp.layout.stateDim());
  q_diag.head<6>().setConstant(b.settings.momentum_weight);
  // An end effector on the base (no arm: the operator moves the body) is the base's position
  // task itself: a soft nominal base position would only pull against it.
  const bool ee_on_base = eeOnBase(b);
  q_diag.segment<3>(6).setConstant(ee_on_base ? 0.0 : b.settings.base_position_weight);
  // Likewise its linear momentum: moving the body at v_d is m v_d of it, which a momentum cost
  // would make lag behind x_d in proportion to the speed.
  if (ee_on_base) q_diag.head<3>().setZero();
  // And the legs' posture: with every foot planted, the base pose fixes the leg joints, so a
  // nominal posture on them is one more pull on the body.
  q_diag.segment(12, nj).setConstant(ee_on_base ? 0.0 : b.settings.task.joint_posture_weight);
  q_diag.segment<3>(9).setConstant(b.settings.base_orientation_weight);
  // Walking, the base's (x, y, yaw) and horizontal momentum follow the walk plan instead.
  if (b.out.walk) {
    q_diag.segment<2>(6).setZero();
    q_diag(9) = 0.0;
    q_diag.head<2>().setZero();
  }
  return q_diag;
}

/// The weight on the contact forces' departure from the nominal pose's gravity compensation. When
/// the operator moves the body, its CoM moves over the feet and the forces must shift between them
/// to hold it: for a lateral shift d across feet spread W (twice the feet's smallest standard
/// deviation about their centre in the ground plane) each foot's force changes by about m g d / W
/// over the feet, a cost w_f (m g / W)^2 d^2 that pulls the body back against the end effector's
/// w_ee d^2. With w_f = 0.02 w_ee (W / m g)^2 that pull is 2 % of the task (never above the
/// setting); with an arm, the body stays put and the setting holds.
double contactForceWeight(LeggedBuild& b) {
  const double setting = b.settings.contact_force_weight;
  if (!eeOnBase(b)) return setting;
  Eigen::MatrixX2d feet(b.info.num_feet, 2);
  for (int i = 0; i < b.info.num_feet; ++i) {
    feet.row(i) = b.nominal.placement(b.info.foot_frames[i]).translation.head<2>().transpose();
  }
  const Eigen::MatrixX2d centred = feet.rowwise() - feet.colwise().mean();
  const Eigen::Matrix2d covariance = centred.transpose() * centred / b.info.num_feet;
  const double spread = 2.0 * std::sqrt(std::max(0.0, covariance.eigenvalues().real().minCoeff()));
  const double weight_force = b.info.mass * b.model.gravity_world.norm();
  const double w_ee = b.settings.task.ee_position_weight.minCoeff();
  const double scaled = 0.02 * w_ee * spread * spread / (weight_force * weight_force);
  if (!(scaled < setting)) return setting;
  b.out.adaptations.push_back(
      "contact_force_weight " + std::to_string(scaled) + " (setting " + std::to_string(setting) +
      "): the operator moves the body, whose weight " + std::to_string(weight_force) +
      " N shifts between feet spread " + std::to_string(spread) +
      " m; the forces' pull on it held to 2 % of the end-effector weight");
  return scaled;
}

/// The joints' position-limit margins (jointLimitMargins): with the body the end effector, every
/// joint's (a pull towards mid-range of the legs would hold the body back), said as an
/// adaptation; with an arm, only the joints that move neither it nor a foot.
std::vector<double> jointLimitMargins(LeggedBuild& b) {
  const bool body = eeOnBase(b);
  std::vector<double> margins =
      tether::jointLimitMargins(b.model, b.out.ocp.ee_frame, b.info.foot_frames, body);
  if (body) {
    b.out.adaptations.push_back(
        "joint limits: each acts only near its limit (within 20 % of its range, or half its "
        "nominal's distance to it) and not at all between (the operator moves the body: a pull "
        "towards mid-range would hold it back)");
  }
  return margins;
}

/// "posture_and_input" (the nominal posture, the forces around gravity compensation, the joint
/// velocities) and "posture_final", the same posture at the end of the horizon.
void addPostureCosts(LeggedBuild& b) {
  const TeleopOcp& ocp = b.out.ocp;
  const int nf = b.info.num_feet;
  const Vector q_diag = postureWeights(b);
  Vector r_diag(b.info.inputDim());
  r_diag.head(3 * nf).setConstant(contactForceWeight(b));
  r_diag.tail(b.info.num_joints).setConstant(b.settings.task.joint_velocity_weight);
  Vector x_ref = Vector::Zero(ocp.layout.stateDim());
  x_ref.head(b.info.stateDim()) = ocp.x_nominal;
  b.problem.addStageCost("posture_and_input",
                         std::make_shared<QuadraticStageCost>(q_diag.asDiagonal().toDenseMatrix(),
                                                              r_diag.asDiagonal().toDenseMatrix(),
                                                              x_ref, ocp.u_nominal));
  // So that the last inputs do not spend the momentum.
  b.problem.addTerminalCost("posture_final", std::make_shared<QuadraticTerminalCost>(
                                                 q_diag.asDiagonal().toDenseMatrix(), x_ref));
}

/// Standing keeps a foot's contact terms always active; a trot switches them by the foot's
/// contact state at the node's absolute time.
Activity stanceOf(const LeggedBuild& b, int foot) {
  if (b.out.walk) {
    return Activity{[walk = b.out.walk, foot](double t) {
      return inContact(walk->model(), walk->solvePlan(), foot, t);
    }};
  }
  if (b.settings.gait.type == GaitType::kStanding) return Activity::always();
  return Activity{[gait = b.out.gait_schedule, foot](double t) {
    return gait->inContact(foot, t);
  }};
}

Activity swingOf(const LeggedBuild& b, int foot) {
  if (b.out.walk) {
    return Activity{[walk = b.out.walk, foot](double t) {
      return !inContact(walk->model(), walk->solvePlan(), foot, t);
    }};
  }
  return Activity{[gait = b.out.gait_schedule, foot](double t) {
    return !gait->inContact(foot, t);
  }};
}

/// Per foot: "<foot>_stance_velocity" and, walking, "<foot>_swing_force" and
/// "<foot>_swing_normal_velocity" (the ground is flat at the feet's height in the nominal pose).
void addFootConstraints(LeggedBuild& b) {
  const int nf = b.info.num_feet;
  const bool walking = b.settings.gait.type != GaitType::kStanding || b.out.walk;
  for (int i = 0; i < nf; ++i) {
    const std::string& foot = b.robot.feet[static_cast<std::size_t>(i)];
    b.problem.addProjectedEquality(foot + "_stance_velocity",
                                   std::make_shared<StanceFootVelocityConstraint>(b.info, i),
                                   stanceOf(b, i));
    if (!walking) continue;
    b.problem.addProjectedEquality(foot + "_swing_force",
                                   std::make_shared<SwingFootForceConstraint>(b.info.inputDim(), i),
                                   swingOf(b, i));
    if (b.out.walk) {
      b.problem.addProjectedEquality(
          foot + "_swing_path",
          std::make_shared<SwingFootPathConstraint>(
              b.info, i, b.out.walk, b.out.walk->model().settings.swing_position_gain,
              b.settings.gait.swing_position_gain),
          swingOf(b, i));
      continue;
    }
    b.problem.addProjectedEquality(foot + "_swing_normal_velocity",
                                   std::make_shared<SwingFootVelocityConstraint>(
                                       b.info, i, b.out.gait_schedule,
                                       b.nominal.placement(b.info.foot_frames[i]).translation.z(),
                                       b.settings.gait.swing_position_gain),
                                   swingOf(b, i));
  }
}

/// Walking: "base_tracking", the base on the walk plan's reference, and the plan taken at the
/// start of each solve.
void addBaseTracking(LeggedBuild& b) {
  if (!b.out.walk) return;
  b.problem.addStageCost("base_tracking",
                         std::make_shared<BaseTrackingCost>(b.out.walk, b.info.mass));
  b.problem.setPreSolve([walk = b.out.walk] { walk->beginSolve(); });
}

/// "<foot>_friction_cone" on each stance foot's force (the profile's friction coefficient).
void addFrictionCones(LeggedBuild& b) {
  for (int i = 0; i < b.info.num_feet; ++i) {
    b.problem.addInequality(b.robot.feet[static_cast<std::size_t>(i)] + "_friction_cone",
                            std::make_shared<FrictionConeConstraint>(3 * i, b.robot.friction),
                            b.settings.friction_barrier, stanceOf(b, i));
  }
}

/// A profile obstacle in the base frame (the setup checked that its link is fixed to the base).
BaseObstacle baseObstacle(const LeggedBuild& b, const CollisionObstacle& o,
                          const Transform& base_T) {
  const Transform shape_T = b.nominal.placement(b.model.frameIndex(o.link)) * o.link_to_shape;
  BaseObstacle obstacle;
  obstacle.name = o.link;
  obstacle.rotation = base_T.rotation.transpose() * shape_T.rotation;
  const Eigen::Vector3d center = base_T.inverse().transformPoint(shape_T.translation);
  if (o.kind == CollisionObstacle::Kind::kCylinder) {
    obstacle.kind = BaseObstacle::Kind::kCylinder;
    obstacle.cylinder = BaseCylinder{center, o.size.x(), 0.5 * o.size.z()};
  } else {
    obstacle.kind = BaseObstacle::Kind::kBox;
    obstacle.box = BaseBox{center, 0.5 * o.size};
  }
  return obstacle;
}

/// "self_collision": the profile's spheres on the arm against its obstacles fixed to the base
/// (none without spheres or obstacles).
void addSelfCollision(LeggedBuild& b) {
  if (b.robot.collision_spheres.empty() || b.robot.collision_obstacles.empty()) return;
  const int base_frame = b.model.frameIndex(b.robot.base_link);
  const Transform base_T = b.nominal.placement(base_frame);
  std::vector<BaseObstacle> obstacles;
  for (const CollisionObstacle& o : b.robot.collision_obstacles) {
    obstacles.push_back(baseObstacle(b, o, base_T));
  }
  std::vector<SelfCollisionConstraint::Point> points;
  for (const CollisionSphere& sphere : b.robot.collision_spheres) {
    points.push_back({b.model.frameIndex(sphere.link), sphere.radius});
  }
  b.out.self_collision =
      std::make_shared<SelfCollisionConstraint>(b.out.ocp.model, 6, base_frame, std::move(points),
                                                std::move(obstacles), b.settings.collision_margin);
  b.problem.addInequality("self_collision", b.out.self_collision, b.settings.collision_barrier);
}

}  // namespace

WalkModel makeWalkModel(const RobotSetup& robot, const CentroidalModelInfo& info,
                        const LeggedTaskSettings& settings, const WalkSettings& walk) {
  WalkModel m;
  m.settings = walk;
  GaitSettings trot = settings.gait;
  trot.type = GaitType::kTrot;
  m.gait = std::make_shared<const GaitSchedule>(
      trot, GaitSchedule::footGroups(info.num_feet, robot.profile().gait_groups));
  const RobotModel& model = robot.model();
  KinematicsCache nominal(model);
  nominal.update(model.nominal_configuration);
  const Eigen::Vector3d base = model.nominal_configuration.head<3>();
  const double yaw = model.nominal_configuration(3);
  const Eigen::Matrix3d R_yaw = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.num_feet = info.num_feet;
  double feet_z = 0.0;
  for (int i = 0; i < info.num_feet; ++i) {
    const Eigen::Vector3d p = nominal.placement(info.foot_frames[i]).translation;
    m.foot_offset[i] = (R_yaw.transpose() * (p - base)).head<2>();
    feet_z += p.z() / info.num_feet;
  }
  m.ee_offset =
      (R_yaw.transpose() * (nominal.placement(robot.eeFrame()).translation - base)).head<2>();
  RobotData data(model);
  m.com_height = centerOfMass(model, data, model.nominal_configuration).z() - feet_z;
  m.gravity = model.gravity_world.norm();
  return m;
}

LeggedOcp buildLeggedOcp(const RobotSetup& robot, const LeggedTaskSettings& settings,
                         ControllerMode mode, const WalkSettings& walk) {
  if (!robot.floating()) {
    throw std::invalid_argument("teleop: " + robot.profile().urdf_path +
                                " has a fixed base: it needs the arm problem");
  }
  LeggedOcp out;
  setUpCentroidalModel(robot, out.ocp, out.info);
  makeAugmentedProblem(out.info, settings.task, mode, out.ocp);
  out.gait_schedule = std::make_shared<const GaitSchedule>(
      settings.gait, GaitSchedule::footGroups(out.info.num_feet, robot.profile().gait_groups));
  if (walk.enabled) {
    out.walk = std::make_shared<WalkPlanBoard>(makeWalkModel(robot, out.info, settings, walk));
  }
  LeggedBuild b(robot.profile(), settings, out);
  addEndEffectorCosts(b);
  addPostureCosts(b);
  addBaseTracking(b);
  addFootConstraints(b);
  addFrictionCones(b);
  addJointLimits(b.problem, b.model, 6, 3 * out.info.num_feet, settings.task.limit_barrier,
                 jointLimitMargins(b));
  addSelfCollision(b);
  return out;
}

}  // namespace tether
