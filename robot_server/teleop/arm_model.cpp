#include "robot_server/teleop/arm_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "robot_server/ocp/constraint.hpp"
#include "robot_server/teleop/end_effector_costs.hpp"

namespace tether {

void ArmKinematicSystem::flow(double, ConstVectorRef, ConstVectorRef u, SystemData*,
                              VectorRef dxdt) const {
  dxdt = u;
}

void ArmKinematicSystem::linearize(double, ConstVectorRef, ConstVectorRef u, SystemData*,
                                   VectorRef dxdt, MatrixRef A, MatrixRef B) const {
  dxdt = u;
  A.setZero();
  B.setIdentity();
}

void addEndEffectorPositionCost(OptimalControlProblem& problem, const TeleopOcp& ocp,
                                const FrameInState& ee, const EndEffectorTaskSettings& task) {
  const TargetAugmentation& layout = ocp.layout;
  const bool switched = layout.hasOrientationEngaged() && task.ee_position_target_weight.any();
  problem.addStageCost("ee_position", std::make_shared<EndEffectorPositionCost>(
                                          ee, layout.xdOffset(), task.ee_position_weight,
                                          switched ? layout.orientationEngagedOffset() : -1,
                                          task.ee_position_target_weight));
}

void addEndEffectorOrientationCost(OptimalControlProblem& problem, const TeleopOcp& ocp,
                                   const FrameInState& ee, double weight) {
  if (ocp.layout.extensions.orientation) {
    const TargetAugmentation& layout = ocp.layout;
    problem.addStageCost(
        "ee_orientation",
        std::make_shared<EndEffectorOrientationTargetCost>(
            ee, ocp.ee_rotation_ref, layout.thetaOffset(), weight,
            layout.hasOrientationEngaged() ? layout.orientationEngagedOffset() : -1,
            layout.extensions.orientation_target_weight));
  } else {
    problem.addStageCost("ee_orientation", std::make_shared<EndEffectorOrientationCost>(
                                               ee, ocp.ee_rotation_ref, weight));
  }
}

BoxBarrierCost::BoxBarrierCost(std::vector<Bound> bounds, RelaxedBarrier barrier)
    : bounds_(std::move(bounds)), barrier_(barrier) {
  for (const Bound& b : bounds_) {
    if (!(b.lower < b.upper)) {
      throw std::invalid_argument("teleop: BoxBarrierCost: bound on " +
                                  std::string(b.on_input ? "input " : "state ") +
                                  std::to_string(b.index) + " needs lower < upper");
    }
  }
}

namespace {

/// The barrier of one side at distance h from its limit: value, slope and curvature; with a
/// margin m > 0, B(h) - B(m) - B'(m) (h - m) below m and 0 beyond.
struct SideBarrier {
  double value = 0.0, slope = 0.0, curvature = 0.0;
};
SideBarrier sideBarrier(const RelaxedBarrier& barrier, double h, double margin) {
  if (margin > 0.0 && h >= margin) return {};
  SideBarrier s{barrier.value(h), barrier.derivative(h), barrier.secondDerivative(h)};
  if (margin > 0.0) {
    s.value -= barrier.value(margin) + barrier.derivative(margin) * (h - margin);
    s.slope -= barrier.derivative(margin);
  }
  return s;
}

}  // namespace

double BoxBarrierCost::value(double, ConstVectorRef x, ConstVectorRef u, TermData&) const {
  double sum = 0.0;
  for (const Bound& b : bounds_) {
    const double z = b.on_input ? u(b.index) : x(b.index);
    sum += sideBarrier(barrier_, z - b.lower, b.margin).value +
           sideBarrier(barrier_, b.upper - z, b.margin).value;
  }
  return sum;
}

void BoxBarrierCost::addQuadraticApproximation(double, ConstVectorRef x, ConstVectorRef u,
                                               double scale, TermData&,
                                               QuadraticModel& model) const {
  for (const Bound& b : bounds_) {
    const double z = b.on_input ? u(b.index) : x(b.index);
    const SideBarrier lo = sideBarrier(barrier_, z - b.lower, b.margin);
    const SideBarrier hi = sideBarrier(barrier_, b.upper - z, b.margin);
    model.value += scale * (lo.value + hi.value);
    const double d1 = scale * (lo.slope - hi.slope);
    const double d2 = scale * (lo.curvature + hi.curvature);
    if (b.on_input) {
      model.du(b.index) += d1;
      model.duu(b.index, b.index) += d2;
    } else {
      model.dx(b.index) += d1;
      model.dxx(b.index, b.index) += d2;
    }
  }
}

std::vector<double> jointLimitMargins(const RobotModel& model, int ee_frame,
                                      const std::vector<int>& foot_frames, bool all) {
  constexpr double kMarginOfRange = 0.2;
  auto moves = [&](int body, int frame) {
    const std::vector<int>& s =
        model
            .supports[static_cast<std::size_t>(model.frames[static_cast<std::size_t>(frame)].body)];
    return std::find(s.begin(), s.end(), body) != s.end();
  };
  std::vector<double> margins(model.joint_limits.size(), 0.0);
  bool any = false;
  for (std::size_t j = 0; j < margins.size(); ++j) {
    const JointLimits& l = model.joint_limits[j];
    if (!std::isfinite(l.lower) || !std::isfinite(l.upper)) continue;
    const int body = model.num_base_dofs + static_cast<int>(j);
    bool task = moves(body, ee_frame);
    for (const int foot : foot_frames) task = task || moves(body, foot);
    if (!all && task) continue;
    // Never as far in as the nominal: there the barrier stays flat.
    const double q0 = model.nominal_configuration(body);
    const double room = std::min(q0 - l.lower, l.upper - q0);
    margins[j] = std::min(kMarginOfRange * (l.upper - l.lower), 0.5 * room);
    if (!(margins[j] > 0.0)) margins[j] = 0.0;
    any = true;
  }
  return any ? margins : std::vector<double>{};
}

void addJointLimits(OptimalControlProblem& problem, const RobotModel& model, int q_offset,
                    int v_offset, const RelaxedBarrier& barrier,
                    const std::vector<double>& position_margins) {
  std::vector<BoxBarrierCost::Bound> bounds;
  const int qb = model.num_base_dofs;
  for (std::size_t i = 0; i < model.joint_limits.size(); ++i) {
    const JointLimits& l = model.joint_limits[i];
    const int j = static_cast<int>(i);
    if (std::isfinite(l.lower) && std::isfinite(l.upper)) {
      const double margin = i < position_margins.size() ? position_margins[i] : 0.0;
      bounds.push_back({false, q_offset + qb + j, l.lower, l.upper, margin});
    }
    if (!(l.velocity > 0.0)) {
      throw std::invalid_argument("teleop: " + model.source_path + ": joint '" +
                                  model.joint_names[i] + "' needs a velocity limit > 0");
    }
    bounds.push_back({true, v_offset + j, -l.velocity, l.velocity});
  }
  problem.addStageCost("joint_limits",
                       std::make_shared<BoxBarrierCost>(std::move(bounds), barrier));
}

TeleopOcp buildArmOcp(const RobotSetup& robot, const ArmTaskSettings& settings,
                      ControllerMode mode) {
  const EndEffectorTaskSettings& task = settings.task;
  if (robot.floating()) {
    throw std::invalid_argument("teleop: " + robot.profile().urdf_path +
                                " has a floating base: it needs the legged problem");
  }
  TeleopOcp ocp;
  ocp.model = std::make_shared<SharedRobotModel>(robot.model());
  const RobotModel& model = ocp.model->model();
  const int n = model.nq;
  ocp.ee_frame = robot.eeFrame();
  ocp.q_offset = 0;
  ocp.x_nominal = model.nominal_configuration;
  ocp.u_nominal = Vector::Zero(n);

  auto base = std::make_shared<DiscretizedSystem>(std::make_shared<ArmKinematicSystem>(n),
                                                  Integrator::kExplicitEuler);
  auto system =
      std::make_shared<TargetAugmentedSystem>(base, 3, targetPredictionFor(mode), task.augment);
  ocp.layout = system->layout();
  const int nx = ocp.layout.stateDim();
  ocp.problem = std::make_shared<OptimalControlProblem>(system);
  ocp.problem->setSharedDataFactory(RobotWorkspace::factory(ocp.model));

  const FrameInState ee{ocp.model, ocp.ee_frame, 0};
  addEndEffectorPositionCost(*ocp.problem, ocp, ee, task);
  KinematicsCache nominal(model);
  nominal.update(ocp.x_nominal);
  ocp.ee_rotation_ref = nominal.placement(ocp.ee_frame).rotation;
  addEndEffectorOrientationCost(*ocp.problem, ocp, ee, task.ee_orientation_weight);
  Matrix Q = Matrix::Zero(nx, nx);
  Q.topLeftCorner(n, n).diagonal().setConstant(task.joint_posture_weight);
  Vector x_ref = Vector::Zero(nx);
  x_ref.head(n) = ocp.x_nominal;
  ocp.problem->addStageCost("posture_and_input",
                            std::make_shared<QuadraticStageCost>(
                                std::move(Q), Matrix::Identity(n, n) * task.joint_velocity_weight,
                                std::move(x_ref), Vector::Zero(n)));
  addJointLimits(*ocp.problem, model, 0, 0, task.limit_barrier,
                 jointLimitMargins(model, ocp.ee_frame, {}, false));
  return ocp;
}

}  // namespace tether
