#include "robot_server/teleop/legged_model.hpp"

#include <Eigen/Dense>

#include "common/deploy_files.hpp"
#include "robot_server/ocp/target_augmentation.hpp"
#include "robot_server/teleop/end_effector_costs.hpp"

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

LeggedOcp buildLeggedOcp(const LeggedTaskSettings& settings, ControllerMode mode) {
  const EndEffectorTaskSettings& task = settings.task;
  LeggedOcp out;
  TeleopOcp& ocp = out.ocp;
  ocp.profile = std::make_shared<const RobotProfile>(loadTaskProfile(task));
  const RobotProfile& robot = *ocp.profile;
  if (!robot.floating()) {
    throw std::invalid_argument("teleop: " + robot.urdf_path +
                                " has a fixed base: it needs the arm problem");
  }
  ocp.model = std::make_shared<SharedRobotModel>(buildProfileModel(robot));
  const RobotModel& model = ocp.model->model();
  out.info = CentroidalModelInfo::create(ocp.model, robot.feet);
  const CentroidalModelInfo& info = out.info;
  const int n = info.stateDim();
  const int nj = info.num_joints;
  const int nf = info.num_feet;
  ocp.ee_frame = model.frameIndex(robot.end_effector);
  ocp.q_offset = 6;
  ocp.x_nominal = Vector::Zero(n);
  ocp.x_nominal.tail(model.nq) = model.nominal_configuration;
  ocp.u_nominal = gravityCompensatingForces(info, model.nominal_configuration);

  auto base = std::make_shared<DiscretizedSystem>(std::make_shared<CentroidalSystem>(info),
                                                  Integrator::kExplicitEuler);
  auto system =
      std::make_shared<TargetAugmentedSystem>(base, 3, targetPredictionFor(mode), task.augment);
  ocp.layout = system->layout();
  const int nx = ocp.layout.stateDim();
  const int nu = info.inputDim();
  ocp.problem = std::make_shared<OptimalControlProblem>(system);
  OptimalControlProblem& problem = *ocp.problem;

  const FrameInState ee{ocp.model, ocp.ee_frame, 6};
  problem.addStageCost("ee_position", std::make_shared<EndEffectorPositionCost>(
                                          ee, ocp.layout.xdOffset(), task.ee_position_weight));
  KinematicsCache nominal(model);
  nominal.update(model.nominal_configuration);
  ocp.ee_rotation_ref = nominal.placement(ocp.ee_frame).rotation;
  addEndEffectorOrientationCost(problem, ocp, ee, task.ee_orientation_weight);
  Vector q_diag = Vector::Zero(nx);
  q_diag.head<6>().setConstant(settings.momentum_weight);
  // An end effector on the base (no arm: the operator moves the body) is the base's position
  // task itself: a soft nominal base position would only pull against it.
  const bool ee_on_base =
      model.frames[static_cast<std::size_t>(ocp.ee_frame)].body ==
      model.frames[static_cast<std::size_t>(model.frameIndex(robot.base_link))].body;
  q_diag.segment<3>(6).setConstant(ee_on_base ? 0.0 : settings.base_position_weight);
  // Likewise its linear momentum: moving the body at v_d is m v_d of it, which a momentum cost
  // would make lag behind x_d in proportion to the speed.
  if (ee_on_base) q_diag.head<3>().setZero();
  // And the legs' posture: with every foot planted, the base pose fixes the leg joints, so a
  // nominal posture on them is one more pull on the body.
  q_diag.segment(12, nj).setConstant(ee_on_base ? 0.0 : task.joint_posture_weight);
  q_diag.segment<3>(9).setConstant(settings.base_orientation_weight);

  Vector r_diag(nu);
  r_diag.head(3 * nf).setConstant(settings.contact_force_weight);
  r_diag.tail(nj).setConstant(task.joint_velocity_weight);
  Vector x_ref = Vector::Zero(nx);
  x_ref.head(n) = ocp.x_nominal;
  problem.addStageCost("posture_and_input",
                       std::make_shared<QuadraticStageCost>(q_diag.asDiagonal().toDenseMatrix(),
                                                            r_diag.asDiagonal().toDenseMatrix(),
                                                            x_ref, ocp.u_nominal));
  // The same posture at the end of the horizon, so the last inputs do not spend the momentum.
  problem.addTerminalCost("posture_final", std::make_shared<QuadraticTerminalCost>(
                                               q_diag.asDiagonal().toDenseMatrix(), x_ref));

  // Contact-dependent terms: standing keeps them always active (and adds no swing terms); a trot
  // switches each foot's terms by its contact state at the node's absolute time. The ground is
  // flat (as the friction cones assume) at the feet's height in the nominal pose.
  out.gait_schedule = std::make_shared<const GaitSchedule>(
      settings.gait, GaitSchedule::footGroups(nf, robot.gait_groups));
  const std::shared_ptr<const GaitSchedule> gait = out.gait_schedule;
  const bool walking = settings.gait.type != GaitType::kStanding;
  auto stance = [&](int foot) {
    if (!walking) return Activity::always();
    return Activity{[gait, foot](double t) {
      return gait->inContact(foot, t);
    }};
  };
  auto swing = [&](int foot) {
    return Activity{[gait, foot](double t) {
      return !gait->inContact(foot, t);
    }};
  };
  for (int i = 0; i < nf; ++i) {
    const std::string& foot = robot.feet[static_cast<std::size_t>(i)];
    problem.addProjectedEquality(foot + "_stance_velocity",
                                 std::make_shared<StanceFootVelocityConstraint>(info, i),
                                 stance(i));
    if (!walking) continue;
    problem.addProjectedEquality(foot + "_swing_force",
                                 std::make_shared<SwingFootForceConstraint>(nu, i), swing(i));
    problem.addProjectedEquality(
        foot + "_swing_normal_velocity",
        std::make_shared<SwingFootVelocityConstraint>(
            info, i, gait, nominal.placement(info.foot_frames[i]).translation.z(),
            settings.gait.swing_position_gain),
        swing(i));
  }
  for (int i = 0; i < nf; ++i) {
    problem.addInequality(robot.feet[static_cast<std::size_t>(i)] + "_friction_cone",
                          std::make_shared<FrictionConeConstraint>(3 * i, robot.friction),
                          settings.friction_barrier, stance(i));
  }
  addJointLimits(problem, model, 6, 3 * nf, task.limit_barrier);

  // Self-collision: the profile's spheres on the arm against its obstacles fixed to the base.
  if (robot.collision_spheres.empty() || robot.collision_obstacles.empty()) return out;
  const int base_frame = model.frameIndex(robot.base_link);
  const Transform base_T = nominal.placement(base_frame);
  const int base_body = model.frames[static_cast<std::size_t>(base_frame)].body;
  std::vector<BaseObstacle> obstacles;
  for (const CollisionObstacle& o : robot.collision_obstacles) {
    const int frame = model.frameIndex(o.link);
    if (model.frames[static_cast<std::size_t>(frame)].body != base_body) {
      throw std::invalid_argument("teleop: " + robot.profile_path +
                                  ": self_collision obstacle on '" + o.link +
                                  "': the link must be fixed to the base '" + robot.base_link +
                                  "' (no joint between them moves)");
    }
    const Transform shape_T = nominal.placement(frame) * o.link_to_shape;
    BaseObstacle b;
    b.name = o.link;
    b.rotation = base_T.rotation.transpose() * shape_T.rotation;
    const Eigen::Vector3d center = base_T.inverse().transformPoint(shape_T.translation);
    if (o.kind == CollisionObstacle::Kind::kCylinder) {
      b.kind = BaseObstacle::Kind::kCylinder;
      b.cylinder = BaseCylinder{center, o.size.x(), 0.5 * o.size.z()};
    } else {
      b.kind = BaseObstacle::Kind::kBox;
      b.box = BaseBox{center, 0.5 * o.size};
    }
    obstacles.push_back(std::move(b));
  }
  std::vector<SelfCollisionConstraint::Point> points;
  for (const CollisionSphere& sphere : robot.collision_spheres) {
    points.push_back({model.frameIndex(sphere.link), sphere.radius});
  }
  out.self_collision = std::make_shared<SelfCollisionConstraint>(
      ocp.model, 6, base_frame, std::move(points), std::move(obstacles), settings.collision_margin);
  problem.addInequality("self_collision", out.self_collision, settings.collision_barrier);
  return out;
}

}  // namespace tether
