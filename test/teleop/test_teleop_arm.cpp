// The target augmentation and the fixed-base arm's teleoperation MPC: linearizations against
// finite differences, the references of baseline and feedforward, K_aug against a re-solve, the
// mode switch of the policy evaluator, and the settings file.

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "common/deploy_files.hpp"
#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/ocp/ddp_solver.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/end_effector_costs.hpp"
#include "robot_server/teleop/oracle_controller.hpp"
#include "robot_server/teleop/teleop_policy.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"
#include "test/teleop/policy_input.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

TEST(TargetAugmentation, LayoutIndicesFollowTheUnaugmentedState) {
  const TargetAugmentation layout{30, 3};
  EXPECT_EQ(layout.stateDim(), 36);
  EXPECT_EQ(layout.xdOffset(), 30);
  EXPECT_EQ(layout.vdOffset(), 33);
  EXPECT_EQ(layout.indices(), (std::vector<int>{30, 31, 32, 33, 34, 35}));
}

TEST(TargetAugmentation, StepIntegratesTheTargetAndLinearizationMatchesFiniteDifferences) {
  auto inner =
      std::make_shared<DiscretizedSystem>(std::make_shared<test::Nonlinear>(), Integrator::kRk4);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (TargetPrediction prediction :
       {TargetPrediction::kConstantVelocity, TargetPrediction::kHold}) {
    TargetAugmentedSystem system(inner, 3, prediction);
    ASSERT_EQ(system.stateDim(), 8);
    Vector x(8), u(2);
    for (int i = 0; i < 8; ++i) x(i) = uni(rng);
    u << uni(rng), uni(rng);
    const double dt = 0.05;
    Vector x_next(8), x_inner(2);
    auto data = system.createData();
    auto inner_data = inner->createData();
    system.step(0.0, dt, x, u, data.get(), x_next);
    inner->step(0.0, dt, x.head(2), u, inner_data.get(), x_inner);
    EXPECT_LT((x_next.head(2) - x_inner).norm(), 1e-15);
    const Vector expected_xd = prediction == TargetPrediction::kHold
                                   ? Vector(x.segment(2, 3))
                                   : Vector(x.segment(2, 3) + dt * x.tail(3));
    EXPECT_LT((x_next.segment(2, 3) - expected_xd).norm(), 1e-15);
    EXPECT_LT((x_next.tail(3) - x.tail(3)).norm(), 1e-15);

    Matrix A = Matrix::Constant(8, 8, 7.0), B = Matrix::Constant(8, 2, 7.0);  // garbage in
    system.linearize(0.0, dt, x, u, data.get(), x_next, A, B);
    Matrix AB(8, 10);
    AB << A, B;
    EXPECT_LT((AB - test::discreteJacobian(system, 0.0, dt, x, u)).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TeleopOcp armOcp(ControllerMode mode) {
  return buildArmOcp(test::armSetup(), ArmTaskSettings{}, mode);
}

Vector augmentedArmState(const TeleopOcp& ocp, const Eigen::Vector3d& x_d,
                         const Eigen::Vector3d& v_d) {
  Vector x(ocp.layout.stateDim());
  x << ocp.x_nominal, x_d, v_d;
  return x;
}

TEST(ArmTeleop, CostAndConstraintLinearizationsMatchFiniteDifferences) {
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented);
  const OptimalControlProblem& problem = *ocp.problem;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  for (int trial = 0; trial < 5; ++trial) {
    Vector x = augmentedArmState(ocp, ocp.eePosition(ocp.x_nominal), Eigen::Vector3d(0.1, 0, 0));
    for (int i = 0; i < x.size(); ++i) x(i) += uni(rng);
    Vector u(problem.inputDim());
    for (int i = 0; i < u.size(); ++i) u(i) = uni(rng);
    test::expectStageCostModelsMatchFiniteDifferences(problem, x, u);
    for (const InequalityTerm& in : problem.inequalities()) {
      const Matrix J = test::analyticConstraintJacobian(*in.term, 0.0, x, u);
      EXPECT_LT((J - test::constraintJacobian(*in.term, 0.0, x, u)).cwiseAbs().maxCoeff(), 1e-8)
          << in.name;
    }
  }
}

/// The quadratic model of one stage cost at (x, u) through data, with the cost's value.
QuadraticModel costModel(const StageCost& cost, const Vector& x, const Vector& u, TermData& data,
                         double& value) {
  QuadraticModel model(static_cast<int>(x.size()), static_cast<int>(u.size()));
  model.setZero();
  cost.addQuadraticApproximation(0.0, x, u, 1.0, data, model);
  value = cost.value(0.0, x, u, data);
  return model;
}

void expectSameModel(const QuadraticModel& a, const QuadraticModel& b, const char* what) {
  EXPECT_EQ(a.value, b.value) << what;
  EXPECT_EQ(a.dx, b.dx) << what;
  EXPECT_EQ(a.dxx, b.dxx) << what;
}

TEST(ArmTeleop, KinematicCostThroughTwoWorkspacesMatchesFreshEvaluationsAndFiniteDifferences) {
  // Two workers' data (each on its own RobotWorkspace from the problem's factory) evaluated
  // interleaved at two different states: each must give what a fresh data object gives at its
  // state, bit for bit, and the gradient of the cost there. Kinematics kept in one place for both
  // (a shared cache) would hand one worker the other's frames.
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented);
  const OptimalControlProblem& problem = *ocp.problem;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  Vector xa = augmentedArmState(ocp, ocp.eePosition(ocp.x_nominal), Eigen::Vector3d::Zero());
  Vector xb = xa;
  for (int i = 0; i < 6; ++i) {
    xa(i) += uni(rng);
    xb(i) += uni(rng);
  }
  const Vector u = Vector::Zero(problem.inputDim());
  const std::unique_ptr<SharedData> workspace_a = problem.createSharedData();
  const std::unique_ptr<SharedData> workspace_b = problem.createSharedData();
  ASSERT_NE(dynamic_cast<RobotWorkspace*>(workspace_a.get()), nullptr);
  int checked = 0;
  for (const StageCostTerm& c : problem.stageCosts()) {
    if (c.name != "ee_position" && c.name != "ee_orientation") continue;
    const std::unique_ptr<TermData> data_a = c.term->createData(workspace_a.get());
    const std::unique_ptr<TermData> data_b = c.term->createData(workspace_b.get());
    double fresh_value_a = 0.0, fresh_value_b = 0.0;
    const QuadraticModel fresh_a = costModel(*c.term, xa, u, *c.term->createData(), fresh_value_a);
    const QuadraticModel fresh_b = costModel(*c.term, xb, u, *c.term->createData(), fresh_value_b);
    ASSERT_GT(std::abs(fresh_value_a - fresh_value_b), 1e-6) << c.name;
    for (int round = 0; round < 2; ++round) {
      double value_a = 0.0, value_b = 0.0;
      const QuadraticModel model_a = costModel(*c.term, xa, u, *data_a, value_a);
      const QuadraticModel model_b = costModel(*c.term, xb, u, *data_b, value_b);
      EXPECT_EQ(value_a, fresh_value_a) << c.name;
      EXPECT_EQ(value_b, fresh_value_b) << c.name;
      expectSameModel(model_a, fresh_a, "a");
      expectSameModel(model_b, fresh_b, "b");
      // Values alone, interleaved the other way round.
      EXPECT_EQ(c.term->value(0.0, xb, u, *data_b), fresh_value_b) << c.name;
      EXPECT_EQ(c.term->value(0.0, xa, u, *data_a), fresh_value_a) << c.name;
      // Worker a moves on to b's state and back (the next round starts at a's again).
      double moved_value = 0.0;
      const QuadraticModel moved = costModel(*c.term, xb, u, *data_a, moved_value);
      EXPECT_EQ(moved_value, fresh_value_b) << c.name;
      expectSameModel(moved, fresh_b, "a at b");
    }
    for (const auto& [x, model] : {std::pair{&xa, &fresh_a}, std::pair{&xb, &fresh_b}}) {
      Vector grad(problem.stateDim() + problem.inputDim());
      grad << model->dx, model->du;
      const Vector fd = test::costGradient(*c.term, 0.0, *x, u);
      EXPECT_LT((grad - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.norm())) << c.name;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 2);
}

TEST(ArmTeleop, TermDataOnAnotherModelsWorkspaceIsRefused) {
  const TeleopOcp a = armOcp(ControllerMode::kAugmented);
  const TeleopOcp b = armOcp(ControllerMode::kAugmented);
  const std::unique_ptr<SharedData> other = b.problem->createSharedData();
  EXPECT_THROW(a.problem->stageCosts()[0].term->createData(other.get()), std::invalid_argument);
}

TEST(ArmTeleop, OrientationCostGaussNewtonHessianIsExactAtTheReference) {
  // At R = R_ref the residual is zero, so the Gauss-Newton Hessian is the true Hessian.
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented);
  const StageCostTerm& c = ocp.problem->stageCosts()[1];
  ASSERT_EQ(c.name, "ee_orientation");
  const Vector x = augmentedArmState(ocp, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const Vector u = Vector::Zero(ocp.problem->inputDim());
  QuadraticModel model(ocp.problem->stateDim(), ocp.problem->inputDim());
  c.term->addQuadraticApproximation(0.0, x, u, 1.0, *c.term->createData(), model);
  EXPECT_NEAR(model.value, 0.0, 1e-20);
  const double eps = 1e-4;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      auto at = [&](double di, double dj) {
        Vector xx = x;
        xx(i) += di;
        xx(j) += dj;
        return c.term->value(0.0, xx, u, *c.term->createData());
      };
      const double fd =
          (at(eps, eps) - at(eps, -eps) - at(-eps, eps) + at(-eps, -eps)) / (4 * eps * eps);
      EXPECT_NEAR(model.dxx(i, j), fd, 1e-5 * std::max(1.0, std::abs(fd))) << i << "," << j;
    }
  }
}

SolverSettings convergedSettings() {
  SolverSettings s;
  s.horizon = 1.0;
  s.num_nodes = 50;
  s.max_iterations = 100;
  s.num_threads = 1;
  s.merit_tolerance = 1e-12;
  return s;
}

TEST(ArmTeleop, FeedforwardPredictsTheIntegratedReferenceAndBaselineHoldsIt) {
  const Eigen::Vector3d v_d(0.2, -0.1, 0.05);
  for (ControllerMode mode : {ControllerMode::kBaseline, ControllerMode::kFeedforward}) {
    const TeleopOcp ocp = armOcp(mode);
    const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal) + Eigen::Vector3d(0.05, 0.0, 0.0);
    TeleopPolicyEvaluator evaluator(mode, ocp.layout);
    Vector x0(ocp.layout.stateDim());
    evaluator.observation(ocp.x_nominal, {x_d, v_d}, x0);
    DdpSolver solver(ocp.problem, convergedSettings());
    const double t0 = 2.0;
    const SolverResult& result = solver.solve(t0, x0, ocp.coldStartInputs(50));
    ASSERT_TRUE(result.ok()) << result.message;
    const Eigen::MatrixXd y_d = targetReference(mode, x_d, v_d, solver.times(), t0);
    const Eigen::MatrixXd predicted = solver.states().middleRows(ocp.layout.xdOffset(), 3);
    EXPECT_LT((predicted - y_d).cwiseAbs().maxCoeff(), 1e-12) << controllerModeName(mode);
    // The paper's formula at node i of n: x_d + (i/n) v_d T.
    const int n = 50;
    for (int i = 0; i <= n; i += 10) {
      const Eigen::Vector3d paper =
          mode == ControllerMode::kBaseline ? x_d : Eigen::Vector3d(x_d + (double(i) / n) * v_d);
      EXPECT_LT((predicted.col(i) - paper).norm(), 1e-12) << controllerModeName(mode) << i;
    }
    // The arm follows: at the end of the horizon it is closer to the reference than it started.
    const Eigen::Vector3d ee_end = ocp.eePosition(solver.states().col(n).head(6));
    EXPECT_LT((ee_end - y_d.col(n)).norm(),
              0.5 * (ocp.eePosition(ocp.x_nominal) - y_d.col(n)).norm())
        << controllerModeName(mode);
  }
}

TEST(ArmTeleop, KaugPredictsTheReSolvedFirstInputToFirstOrder) {
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented);
  const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal) + Eigen::Vector3d(0.05, 0.03, -0.02);
  const Eigen::Vector3d v_d(0.1, 0.0, 0.05);
  DdpSolver solver(ocp.problem, convergedSettings());
  const Vector x0 = augmentedArmState(ocp, x_d, v_d);
  ASSERT_TRUE(solver.solve(0.0, x0, ocp.coldStartInputs(50)).ok());
  FeedbackPolicy policy;
  solver.fillPolicy(policy);
  TeleopPolicyEvaluator evaluator(ControllerMode::kAugmented, ocp.layout);
  const Vector u_bar = policy.nominalInputs().col(0);

  const Eigen::Vector3d step_xd(1.0, -0.5, 0.7), step_vd(-0.5, 1.0, 0.3);
  for (double eps : {4e-3, 1e-3}) {
    const Eigen::Vector3d x_d_new = x_d + eps * step_xd, v_d_new = v_d + eps * step_vd;
    Vector u_pred(6);
    test::policyInput(evaluator, policy, 0.0, ocp.x_nominal, {x_d_new, v_d_new}, u_pred);
    DdpSolver resolve(ocp.problem, convergedSettings());
    ASSERT_TRUE(resolve.solve(0.0, augmentedArmState(ocp, x_d_new, v_d_new), policy).ok());
    const Vector u_true = resolve.inputs().col(0);
    const double change = (u_true - u_bar).norm();
    const double error = (u_pred - u_true).norm();
    // Without feedback the error would be the whole change; K_aug removes all but a few percent.
    // What remains is first order too: the Gauss-Newton Hessian drops the residual times the
    // kinematics' second derivatives, so the gains are those of a slightly different problem.
    EXPECT_GT(change, 0.1 * eps);
    EXPECT_LT(error, 0.1 * change) << "eps " << eps;
  }
}

TEST(ArmTeleop, PolicyEvaluatorAppliesFeedbackPerMode) {
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented);
  const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal) + Eigen::Vector3d(0.05, 0, 0);
  DdpSolver solver(ocp.problem, convergedSettings());
  ASSERT_TRUE(
      solver
          .solve(0.0, augmentedArmState(ocp, x_d, Eigen::Vector3d::Zero()), ocp.coldStartInputs(50))
          .ok());
  FeedbackPolicy policy;
  solver.fillPolicy(policy);
  const double t = 0.113;  // between nodes
  Vector x_bar(ocp.layout.stateDim()), u_bar(6);
  policy.nominalState(t, x_bar);
  policy.nominalInput(t, u_bar);
  const Eigen::Vector3d x_d_new =
      x_bar.segment<3>(ocp.layout.xdOffset()) + Eigen::Vector3d(0.01, 0, 0);
  const Eigen::Vector3d v_d_new(0.0, 0.02, 0.0);
  const Vector x_meas = x_bar.head(6) + Vector::Constant(6, 0.01);
  Vector x_full(ocp.layout.stateDim());
  x_full << x_meas, x_d_new, v_d_new;
  Vector expected_full(6), expected_aug(6), u(6);
  policy.evaluate(t, x_full, expected_full);
  Vector x_aug_only = x_full;
  x_aug_only.head(6) = x_bar.head(6);
  policy.evaluate(t, x_aug_only, expected_aug);
  for (ControllerMode mode : {ControllerMode::kBaseline, ControllerMode::kFeedforward,
                              ControllerMode::kAugmented, ControllerMode::kFullFeedback}) {
    TeleopPolicyEvaluator evaluator(mode, ocp.layout);
    test::policyInput(evaluator, policy, t, x_meas, {x_d_new, v_d_new}, u);
    const Vector& expected = mode == ControllerMode::kAugmented      ? expected_aug
                             : mode == ControllerMode::kFullFeedback ? expected_full
                                                                     : u_bar;
    EXPECT_LT((u - expected).cwiseAbs().maxCoeff(), 1e-12) << controllerModeName(mode);
  }
  EXPECT_GT((expected_aug - u_bar).norm(), 1e-4);  // the feedback does something
}

TEST(ArmTeleop, OracleTracksTheTrueTargetAtEveryTick) {
  // The oracle's input after a target jump is the converged optimum's for the new target, where a
  // policy computed for the old target (no feedback) would still hold the old input.
  const TeleopOcp ocp = armOcp(ControllerMode::kOracle);
  TeleopMpcSettings settings;
  settings.oracle_iterations = 60;
  OracleController oracle(ocp.problem, settings, ocp.coldStartInputs(settings.numNodes()));
  const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal);
  Vector u_old(6), u_new(6);
  oracle.input(0.0, augmentedArmState(ocp, x_d, Eigen::Vector3d::Zero()), u_old);
  const Vector x_jump =
      augmentedArmState(ocp, x_d + Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d::Zero());
  const SolverResult& result = oracle.input(0.0025, x_jump, u_new);
  ASSERT_TRUE(result.ok()) << result.message;
  DdpSolver reference(ocp.problem, convergedSettings());
  ASSERT_TRUE(reference.solve(0.0025, x_jump, ocp.coldStartInputs(50)).ok());
  EXPECT_LT((u_new - reference.inputs().col(0)).norm(), 1e-4 * reference.inputs().col(0).norm());
  EXPECT_GT((u_new - u_old).norm(), 0.05);
}

TEST(TeleopSettings, DeployedFileLoadsAndErrorsNameFileKeyAndValue) {
  const TeleopSettings s = loadServerSettings(projectFile("deploy/robot.yaml")).teleop;
  EXPECT_EQ(s.mpc.mode, ControllerMode::kAugmented);
  EXPECT_DOUBLE_EQ(s.mpc.horizon, 1.0);
  EXPECT_EQ(s.mpc.numNodes(), 50);
  EXPECT_EQ(s.mpc.iterations_per_call, 1);
  EXPECT_EQ(s.mpc.toMpcSettings().solver.num_nodes, 50);

  auto error_of = [](const std::string& text) {
    try {
      const ConfigFile file = ConfigFile::fromString(text, "robot.yaml");
      readTeleopSettings(file.root());
      file.finish();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string base = "mpc: {mode: augmented, horizon: 1.0, node_spacing: 0.02";
  EXPECT_NE(error_of("mpc: {mode: fast, horizon: 1.0, node_spacing: 0.02}")
                .find("robot.yaml: mpc.mode must be one of baseline, feedforward, augmented, "
                      "full_feedback, oracle (got 'fast')"),
            std::string::npos);
  EXPECT_NE(error_of("mpc: {mode: augmented, horizon: -1, node_spacing: 0.02}")
                .find("robot.yaml: mpc.horizon must be > 0 (got -1)"),
            std::string::npos);
  EXPECT_NE(error_of("mpc: {mode: baseline, horizon: 1.0, node_spacing: 2.0}")
                .find("mpc.node_spacing must be in (0, mpc.horizon] (got 2.0)"),
            std::string::npos);
  EXPECT_NE(error_of(base + "}\nlegged_manipulator: {cage_radius: 0.1}")
                .find("legged_manipulator.cage_radius describes the robot: it moved to the robot "
                      "profile (self_collision.obstacles"),
            std::string::npos);
  EXPECT_NE(error_of(base + ", horizn: 1}").find("horizn"), std::string::npos);
  EXPECT_EQ(error_of(base + "}"), "no error");
}

}  // namespace
}  // namespace tether
