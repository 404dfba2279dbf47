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
  Eigen::Matrix<double, 3, CentroidalModelInfo::kNumFeet> M;
  for (int i = 0; i < CentroidalModelInfo::kNumFeet; ++i) {
    const Eigen::Vector3d r = data.frame_placement[info.foot_frames[i]].translation - com;
    M.col(i) << 1.0, r.y(), r.x();
  }
  const Eigen::Vector3d b(-info.mass * model.gravity_world.z(), 0.0, 0.0);
  const Eigen::Vector4d f_z = M.transpose() * (M * M.transpose()).ldlt().solve(b);
  Vector u = Vector::Zero(info.inputDim());
  for (int i = 0; i < CentroidalModelInfo::kNumFeet; ++i) u(3 * i + 2) = f_z(i);
  return u;
}

LeggedOcp buildLeggedOcp(const LeggedTaskSettings& settings, ControllerMode mode) {
  const EndEffectorTaskSettings& task = settings.task;
  LeggedOcp out;
  TeleopOcp& ocp = out.ocp;
  ocp.model = std::make_shared<SharedRobotModel>(
      RobotModel::fromUrdf(projectFile(task.urdf), BaseType::kFloating));
  const RobotModel& model = ocp.model->model();
  out.info = CentroidalModelInfo::create(ocp.model, {"LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"});
  const CentroidalModelInfo& info = out.info;
  const int n = info.stateDim();
  const int nj = info.num_joints;
  ocp.ee_frame = model.frameIndex(task.ee_frame);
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
  q_diag.segment<3>(6).setConstant(settings.base_position_weight);
  q_diag.segment<3>(9).setConstant(settings.base_orientation_weight);
  q_diag.segment(12, nj).setConstant(task.joint_posture_weight);
  Vector r_diag(nu);
  r_diag.head(12).setConstant(settings.contact_force_weight);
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
  out.gait_schedule = std::make_shared<const GaitSchedule>(settings.gait);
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
  static const char* kFootNames[] = {"LF", "LH", "RF", "RH"};
  for (int i = 0; i < CentroidalModelInfo::kNumFeet; ++i) {
    problem.addProjectedEquality(std::string(kFootNames[i]) + "_stance_velocity",
                                 std::make_shared<StanceFootVelocityConstraint>(info, i),
                                 stance(i));
    if (!walking) continue;
    problem.addProjectedEquality(std::string(kFootNames[i]) + "_swing_force",
                                 std::make_shared<SwingFootForceConstraint>(nu, i), swing(i));
    problem.addProjectedEquality(
        std::string(kFootNames[i]) + "_swing_normal_velocity",
        std::make_shared<SwingFootVelocityConstraint>(
            info, i, gait, nominal.placement(info.foot_frames[i]).translation.z(),
            settings.gait.swing_position_gain),
        swing(i));
  }
  for (int i = 0; i < CentroidalModelInfo::kNumFeet; ++i) {
    problem.addInequality(
        std::string(kFootNames[i]) + "_friction_cone",
        std::make_shared<FrictionConeConstraint>(3 * i, settings.friction_coefficient),
        settings.friction_barrier, stance(i));
  }
  addJointLimits(problem, model, 6, 12, task.limit_barrier);

  const int base_frame = model.frameIndex("base");
  const Transform base_T = nominal.placement(base_frame);
  const Transform cage_T = nominal.placement(model.frameIndex("lidar_cage"));
  BaseCylinder cage;
  cage.center = base_T.inverse().transformPoint(cage_T.translation);
  cage.radius = settings.cage_radius;
  cage.half_height = 0.5 * settings.cage_height;
  BaseBox box;
  box.half_extents = 0.5 * settings.base_box_size;
  const double r = settings.ee_collision_radius;
  out.self_collision = std::make_shared<SelfCollisionConstraint>(
      ocp.model, 6, base_frame,
      std::vector<SelfCollisionConstraint::Point>{{ocp.ee_frame, r},
                                                  {model.frameIndex("ft_sensor"), r},
                                                  {model.frameIndex("arm_link5"), r}},
      cage, box, settings.collision_margin);
  problem.addInequality("self_collision", out.self_collision, settings.collision_barrier);
  return out;
}

}  // namespace tether
