// The LiDAR cage constraint with deploy/robot.yaml's barrier and margin: the relaxed barrier's
// derivatives, the open-loop plan for a target at the cage centre, and the real-time iteration
// (1 iteration per call, as deployed) following a target that passes through the cage and stays
// deep inside it: every plan stays outside, the solve never diverges, and it tracks again after.
// Also the oracle controller: re-solved from its own trajectory it reproduces a converged solve.

#include <algorithm>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/ocp/quadratic_model.hpp"
#include "robot_server/ocp/relaxed_barrier.hpp"
#include "robot_server/ocp/term_data.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/kinematics_cache.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/oracle_controller.hpp"
#include "robot_server/teleop/teleop_settings.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

const TeleopSettings& deploySettings() {
  static const TeleopSettings s = loadServerSettings("deploy/robot.yaml").teleop;
  return s;
}

const LeggedOcp& deployLeggedOcp() {
  static const LeggedOcp ocp =
      buildLeggedOcp(test::quadrupedSetup(), deploySettings().legged, ControllerMode::kAugmented);
  return ocp;
}

Eigen::Vector3d cageCentre() {
  const RobotModel& model = deployLeggedOcp().ocp.model->model();
  KinematicsCache kin(model);
  kin.update(model.nominal_configuration);
  return kin.placement(model.frameIndex("lidar_cage")).translation;
}

TEST(CageBarrier, RelaxedBarrierDerivativesMatchFiniteDifferencesAndJoinAtDelta) {
  const RelaxedBarrier b = deploySettings().legged.collision_barrier;
  const double eps = 1e-7 * b.delta;
  for (double h : {-0.05, -3.0 * b.delta, 0.5 * b.delta, 1.5 * b.delta, 10.0 * b.delta, 0.2}) {
    const double d1 = (b.value(h + eps) - b.value(h - eps)) / (2.0 * eps);
    const double d2 = (b.derivative(h + eps) - b.derivative(h - eps)) / (2.0 * eps);
    EXPECT_NEAR(b.derivative(h), d1, 1e-6 * std::max(1.0, std::abs(d1))) << "h = " << h;
    EXPECT_NEAR(b.secondDerivative(h), d2, 1e-5 * std::max(1.0, std::abs(d2))) << "h = " << h;
  }
  // C2 at delta: value, slope and curvature of both branches agree.
  const double below = b.delta * (1.0 - 1e-12), above = b.delta * (1.0 + 1e-12);
  EXPECT_NEAR(b.value(below), b.value(above), 1e-9 * b.mu);
  EXPECT_NEAR(b.derivative(below), b.derivative(above), 1e-6 * b.mu / b.delta);
  EXPECT_NEAR(b.secondDerivative(below), b.secondDerivative(above),
              1e-6 * b.mu / (b.delta * b.delta));
  // Stiff enough against the end-effector pull: a point pulled by the largest position weight
  // towards a target 0.15 m inside the surface stops within the margin (stationary point of
  // B(h) + w/2 (h + 0.15 + margin)^2 in the barrier's quadratic branch).
  const LeggedTaskSettings& legged = deploySettings().legged;
  const double w = legged.task.ee_position_weight.maxCoeff();
  const double pull = w * (0.15 + legged.collision_margin);
  const double curvature = b.mu / (b.delta * b.delta);
  const double h_stop = (2.0 * b.delta * curvature - pull) / (curvature + w);
  EXPECT_GT(h_stop, -0.5 * legged.collision_margin);
}

TEST(JointLimitBarrier, AMarginLeavesTheInteriorFlatAndJoinsTheBarrierSmoothly) {
  const RelaxedBarrier b = deploySettings().legged.task.limit_barrier;
  const double lower = -1.0, upper = 1.0, margin = 0.3;
  const BoxBarrierCost plain({{false, 0, lower, upper, 0.0}}, b);
  const BoxBarrierCost flat({{false, 0, lower, upper, margin}}, b);
  TermData data;
  const Vector u = Vector::Zero(1);
  auto value = [&](const BoxBarrierCost& cost, double z) {
    return cost.value(0.0, Vector::Constant(1, z), u, data);
  };
  auto model = [&](const BoxBarrierCost& cost, double z) {
    QuadraticModel m(1, 1);
    cost.addQuadraticApproximation(0.0, Vector::Constant(1, z), u, 1.0, data, m);
    return m;
  };
  // No margin: the relaxed barrier of both sides, whose pull reaches the middle.
  EXPECT_EQ(value(plain, 0.4), b.value(0.4 - lower) + b.value(upper - 0.4));
  EXPECT_GT(std::abs(model(plain, 0.4).dx(0)), 0.05);
  // With it: nothing between the margins, not even a pull.
  for (const double z : {-0.69, -0.3, 0.0, 0.4, 0.69}) {
    EXPECT_EQ(value(flat, z), 0.0) << z;
    EXPECT_EQ(model(flat, z).dx(0), 0.0) << z;
    EXPECT_EQ(model(flat, z).dxx(0, 0), 0.0) << z;
  }
  // Within a margin of a limit: the barrier less its value and slope at the margin (zero value and
  // slope where it starts), so the same curvature; derivatives match central differences.
  const double h = 1e-6;
  for (const double z : {-0.95, -0.8, -0.71, 0.71, 0.85, 0.99, 1.01}) {
    const double side = z < 0.0 ? z - lower : upper - z;
    const double expected =
        b.value(side) - b.value(margin) - b.derivative(margin) * (side - margin);
    EXPECT_NEAR(value(flat, z), expected, 1e-12) << z;
    const QuadraticModel m = model(flat, z);
    EXPECT_NEAR(m.dx(0), (value(flat, z + h) - value(flat, z - h)) / (2 * h), 1e-5) << z;
    EXPECT_NEAR(m.dxx(0, 0), b.secondDerivative(side), 1e-12) << z;
    EXPECT_GT(value(flat, z), 0.0) << z;  // a cost only, near the limit
  }
  // Continuous in value and slope where the margin begins.
  EXPECT_NEAR(value(flat, upper - margin - 1e-9), 0.0, 1e-12);
  EXPECT_NEAR(model(flat, upper - margin - 1e-9).dx(0), 0.0, 1e-8);
}

TEST(CageBarrier, OpenLoopPlanForATargetAtTheCageCentreKeepsClear) {
  const LeggedOcp& l = deployLeggedOcp();
  const TeleopOcp& ocp = l.ocp;
  const TeleopMpcSettings& mpc = deploySettings().mpc;
  const Eigen::Vector3d c = cageCentre();
  Vector x0(ocp.layout.stateDim());
  x0.setZero();
  x0.head(30) = ocp.x_nominal;
  x0.segment<3>(ocp.layout.xdOffset()) = c;
  SolverSettings s = mpc.toMpcSettings().solver;
  s.max_iterations = mpc.cold_start_iterations;
  DdpSolver solver(ocp.problem, s);
  const SolverResult& result = solver.solve(0.0, x0, ocp.coldStartInputs(mpc.numNodes()));
  ASSERT_TRUE(result.policy_valid) << result.message;
  ASSERT_TRUE(result.ok()) << solverStatusName(result.status) << ": " << result.message;
  const DiscreteSystem& dynamics = ocp.problem->dynamics();
  Vector x = x0;
  const double min_clearance = test::rolloutMinCageDistance(dynamics, solver, *l.self_collision, x);
  EXPECT_GE(min_clearance, 0.0);
  const double start = (ocp.eePosition(ocp.x_nominal) - c).norm();
  const double end = (ocp.eePosition(x.head(30)) - c).norm();
  EXPECT_LT(end, start - 0.1);
}

/// The target path: from the nominal end-effector through the cage centre (reached at 1 s), held
/// there (deep inside) for 1 s, then out to a free point beside the cage, held.
struct ThroughTheCage {
  Eigen::Vector3d ee0, c, out;
  void at(double t, Eigen::Vector3d& x_d, Eigen::Vector3d& v_d) const {
    if (t < 1.0) {
      x_d = ee0 + t * (c - ee0);
      v_d = c - ee0;
    } else if (t < 2.0) {
      x_d = c;
      v_d.setZero();
    } else if (t < 2.5) {
      x_d = c + (t - 2.0) / 0.5 * (out - c);
      v_d = (out - c) / 0.5;
    } else {
      x_d = out;
      v_d.setZero();
    }
  }
};

TEST(CageBarrier, RealTimeIterationFollowsATargetThroughTheCageWithoutEnteringIt) {
  const LeggedOcp& l = deployLeggedOcp();
  const TeleopOcp& ocp = l.ocp;
  const TeleopMpcSettings& mpc = deploySettings().mpc;
  ASSERT_EQ(mpc.iterations_per_call, 1);
  const Eigen::Vector3d c = cageCentre();
  const ThroughTheCage path{ocp.eePosition(ocp.x_nominal), c, c + Eigen::Vector3d(0.25, 0.15, 0.0)};
  RealTimeIterationMpc rti(ocp.problem, mpc.toMpcSettings(), ocp.coldStartInputs(mpc.numNodes()));
  const int na = ocp.layout.base_dim;
  Vector x(ocp.layout.stateDim()), x_plan(ocp.layout.stateDim());
  x.setZero();
  x.head(na) = ocp.x_nominal;
  const double period = 0.014;  // the paper's 70 Hz
  double min_executed = std::numeric_limits<double>::infinity();
  double min_planned = min_executed;
  const int cage = l.self_collision->findObstacle("lidar_cage");
  ASSERT_GE(cage, 0);
  double max_merit = 0.0;
  int solves = 0;
  for (double t = 0.0; t < 3.2; t += period) {
    Eigen::Vector3d x_d, v_d;
    path.at(t, x_d, v_d);
    x.segment<3>(ocp.layout.xdOffset()) = x_d;
    x.segment<3>(ocp.layout.vdOffset()) = v_d;
    const SolverResult& result = rti.update(t, x);
    ++solves;
    ASSERT_TRUE(result.policy_valid) << "t = " << t << ": " << result.message;
    ASSERT_TRUE(std::isfinite(result.merit)) << "t = " << t;
    max_merit = std::max(max_merit, result.merit);
    const FeedbackPolicy& plan = rti.plan();
    // The part of each plan the WBC tracks before the next one (up to two MPC periods) stays
    // outside; later nodes of a one-iteration plan may still cross while the target dives in.
    for (int n = 0; n < plan.numNodes() && plan.times()(n) <= t + 0.04; ++n) {
      const double d = l.self_collision->minClearance(plan.nominalStates().col(n), cage);
      min_planned = std::min(min_planned, d);
    }

    // The robot follows the plan exactly until the next call.
    plan.nominalState(t + period, x_plan);
    x.head(na) = x_plan.head(na);
    min_executed = std::min(min_executed, l.self_collision->minClearance(x, cage));
  }
  EXPECT_GT(solves, 200);
  EXPECT_GE(min_executed, 0.0);
  EXPECT_GE(min_planned, 0.0);
  // It went to the cage (the target's pull is real) ...
  EXPECT_LT(min_executed, deploySettings().legged.collision_margin + 0.01);
  // ... and tracks again once the target has left it: the iteration never diverged.
  EXPECT_LT((ocp.eePosition(x.head(na)) - path.out).norm(), 0.035);
  EXPECT_LT(max_merit, 1e3);
}

TEST(OracleController, ResolvingAlongItsOwnPlanMatchesAConvergedSolveFromThatState) {
  const LeggedOcp& l = deployLeggedOcp();
  const TeleopOcp& ocp = l.ocp;
  TeleopMpcSettings mpc = deploySettings().mpc;
  OracleController oracle(ocp.problem, mpc, ocp.coldStartInputs(mpc.numNodes()));
  const int na = ocp.layout.base_dim;
  Vector x_meas(ocp.layout.stateDim()), u(ocp.problem->dynamics().inputDim());
  x_meas.setZero();
  x_meas.head(na) = ocp.x_nominal;
  const Eigen::Vector3d ee0 = ocp.eePosition(ocp.x_nominal);
  const Eigen::Vector3d v_d(0.0, 0.2, 0.1);
  const double tick = 0.0025;
  // The measured state lags the plan by a little (a WBC tracking error below the tolerance).
  Vector x_bar(ocp.layout.stateDim());
  for (int k = 0; k < 20; ++k) {
    const double t = k * tick;
    x_meas.segment<3>(ocp.layout.xdOffset()) = ee0 + t * v_d;
    x_meas.segment<3>(ocp.layout.vdOffset()) = v_d;
    const SolverResult& result = oracle.input(t, x_meas, u, OracleStart::kOwnTrajectory);
    ASSERT_TRUE(result.policy_valid) << result.message;
    EXPECT_EQ(oracle.anchored(), k == 0) << "tick " << k;
    oracle.plan().nominalState(t + tick, x_bar);
    x_meas.head(na) = x_bar.head(na);
    x_meas(12 + 6) += 1e-3;  // the first arm joint lags by 1 mrad
  }
  EXPECT_EQ(oracle.anchors(), 1);
  // The observation of the last solve is the previous plan's state with the true target, and the
  // oracle's plan is converged there: 60 more iterations from it do not change the first input.
  const Vector x_obs = oracle.observation();
  SolverSettings s = mpc.toMpcSettings().solver;
  s.max_iterations = 60;
  DdpSolver reference(ocp.problem, s);
  reference.solve(19 * tick, x_obs, oracle.plan());
  EXPECT_LT((u.tail(18) - reference.inputs().col(0).tail(18)).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_LT((u.head(12) - reference.inputs().col(0).head(12)).cwiseAbs().maxCoeff(), 0.5);
  // A measured state far from the plan (a contact, a hold) re-anchors on it.
  x_meas(12 + 6) += 0.2;
  oracle.input(20 * tick, x_meas, u, OracleStart::kOwnTrajectory);
  EXPECT_TRUE(oracle.anchored());
  EXPECT_DOUBLE_EQ(oracle.observation()(12 + 6), x_meas(12 + 6));
}

}  // namespace
}  // namespace tether
