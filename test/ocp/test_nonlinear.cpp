// Nonlinear problems: pendulum swing-up, relaxed-barrier state bound, projected and augmented
// Lagrangian equalities, failure reporting, thread-count determinism.

#include <cmath>

#include <gtest/gtest.h>

#include "robot_server/ocp/ddp_solver.hpp"
#include "test/ocp/test_systems.hpp"

namespace tether {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::shared_ptr<OptimalControlProblem> swingUpProblem(Eigen::RowVectorXd input_map) {
  auto system = std::make_shared<DiscretizedSystem>(std::make_shared<test::Pendulum>(input_map),
                                                    Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  const int nu = static_cast<int>(input_map.size());
  Vector upright(2);
  upright << kPi, 0.0;
  problem->addStageCost("upright",
                        std::make_shared<QuadraticStageCost>(
                            Vector(Eigen::Vector2d(1.0, 0.1)).asDiagonal().toDenseMatrix(),
                            Matrix::Identity(nu, nu) * 0.05, upright, Vector::Zero(nu)));
  problem->addTerminalCost(
      "upright_final",
      std::make_shared<QuadraticTerminalCost>(
          Vector(Eigen::Vector2d(200.0, 20.0)).asDiagonal().toDenseMatrix(), upright));
  return problem;
}

SolverSettings swingUpSettings() {
  SolverSettings settings;
  settings.horizon = 3.0;
  settings.num_nodes = 60;
  settings.max_iterations = 100;
  settings.num_threads = 2;
  return settings;
}

TEST(SwingUp, TorqueLimitedSwingUpConvergesFromRestWithMonotoneMerit) {
  // |u| <= 4 N m against m g l = 9.81 N m: the pendulum cannot be lifted directly, it must pump.
  auto problem = swingUpProblem(Eigen::RowVectorXd::Ones(1));
  const double u_max = 4.0;
  const RelaxedBarrier barrier{1e-2, 1e-2};
  Matrix D(2, 1);
  D << 1.0, -1.0;
  problem->addInequality("torque_limit",
                         std::make_shared<LinearStateInputConstraint>(Matrix::Zero(2, 2), D,
                                                                      Vector::Constant(2, u_max)),
                         barrier);
  SolverSettings settings = swingUpSettings();
  settings.horizon = 4.0;
  settings.num_nodes = 80;
  settings.max_iterations = 300;
  DdpSolver solver(problem, settings);
  const Vector x0 = Vector::Zero(2);  // hanging at rest
  const SolverResult& result = solver.solve(0.0, x0, Matrix::Zero(1, 80));
  ASSERT_EQ(result.status, SolverStatus::kConverged) << result.message;
  EXPECT_GT(result.iterations, 10);
  const Vector x_final = solver.states().col(80);
  EXPECT_NEAR(x_final(0), kPi, 0.05);
  EXPECT_NEAR(x_final(1), 0.0, 0.1);
  EXPECT_LE(solver.inputs().cwiseAbs().maxCoeff(), u_max + barrier.delta);
  // Pumping: the pendulum swings to the other side before going up.
  EXPECT_LT(solver.states().row(0).minCoeff(), -0.3);
  double previous = result.initial_merit;
  for (const IterationInfo& info : result.history) {
    EXPECT_LE(info.merit, previous);
    previous = info.merit;
  }
  EXPECT_LT(result.merit, 0.2 * result.initial_merit);
  // First-order optimality of the converged nominal: the feedforward step has (almost) vanished;
  // with Quu ~ R dt = 2.5e-3 a predicted decrease below 1e-9 |merit| allows |k| up to ~4e-3.
  EXPECT_LT(solver.feedforward().cwiseAbs().maxCoeff(), 5e-3);
}

TEST(SwingUp, ResultIsBitIdenticalForOneAndTwoThreads) {
  SolverSettings settings = swingUpSettings();
  settings.num_threads = 1;
  DdpSolver one(swingUpProblem(Eigen::RowVectorXd::Ones(1)), settings);
  settings.num_threads = 2;
  DdpSolver two(swingUpProblem(Eigen::RowVectorXd::Ones(1)), settings);
  const Vector x0 = Vector::Zero(2);
  one.solve(0.0, x0, Matrix::Zero(1, 60));
  two.solve(0.0, x0, Matrix::Zero(1, 60));
  ASSERT_EQ(one.result().iterations, two.result().iterations);
  FeedbackPolicy p1, p2;
  one.fillPolicy(p1);
  two.fillPolicy(p2);
  EXPECT_TRUE(p1.nominalStates() == p2.nominalStates());
  EXPECT_TRUE(p1.nominalInputs() == p2.nominalInputs());
  EXPECT_TRUE(p1.gains() == p2.gains());
  EXPECT_EQ(one.result().merit, two.result().merit);
}

/// Rest-to-rest move of a point mass from p = 0 to p = 1 in 2 s.
std::shared_ptr<OptimalControlProblem> moveProblem() {
  auto system = std::make_shared<DiscretizedSystem>(std::make_shared<test::DoubleIntegrator>(),
                                                    Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  Vector goal(2);
  goal << 1.0, 0.0;
  problem->addStageCost("effort", std::make_shared<QuadraticStageCost>(
                                      Matrix::Zero(2, 2), Matrix::Identity(1, 1) * 0.01,
                                      Vector::Zero(2), Vector::Zero(1)));
  problem->addTerminalCost(
      "goal", std::make_shared<QuadraticTerminalCost>(Matrix::Identity(2, 2) * 100.0, goal));
  return problem;
}

TEST(RelaxedBarrier, StateBoundViolatedWithoutIsRespectedWithin) {
  SolverSettings settings;
  settings.horizon = 2.0;
  settings.num_nodes = 80;
  settings.max_iterations = 100;
  const Vector x0 = Vector::Zero(2);
  const double v_max = 0.6;

  DdpSolver free_solver(moveProblem(), settings);
  free_solver.solve(0.0, x0, Matrix::Zero(1, 80));
  ASSERT_EQ(free_solver.result().status, SolverStatus::kConverged);
  const double v_free = free_solver.states().row(1).maxCoeff();
  ASSERT_GT(v_free, v_max + 0.1) << "the bound must bind for the test to mean anything";

  auto problem = moveProblem();
  const RelaxedBarrier barrier{1e-3, 1e-2};
  Matrix C(1, 2);
  C << 0.0, -1.0;
  problem->addInequality("speed_limit",
                         std::make_shared<LinearStateInputConstraint>(C, Matrix::Zero(1, 1),
                                                                      Vector::Constant(1, v_max)),
                         barrier);
  DdpSolver solver(problem, settings);
  const SolverResult& result = solver.solve(0.0, x0, Matrix::Zero(1, 80));
  ASSERT_EQ(result.status, SolverStatus::kConverged) << result.message;
  const double v_peak = solver.states().leftCols(80).row(1).maxCoeff();
  EXPECT_LE(v_peak, v_max + barrier.delta);
  EXPECT_GT(v_peak, v_max - 0.05);  // the bound is active, not avoided by a wide margin
  EXPECT_NEAR(solver.states()(0, 80), 1.0, 0.05);
}

/// g = u0 - 2 u1 - 0.5 sin(theta): a nonlinear state-input equality, dg/du = [1, -2].
class CouplingConstraint final : public StateInputConstraint {
 public:
  int dim() const override { return 1; }
  void value(double, ConstVectorRef x, ConstVectorRef u, TermData&, VectorRef g) const override {
    g(0) = u(0) - 2.0 * u(1) - 0.5 * std::sin(x(0));
  }
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override {
    value(t, x, u, data, g);
    dg_dx << -0.5 * std::cos(x(0)), 0.0;
    dg_du << 1.0, -2.0;
  }
};

TEST(ProjectedEquality, HoldsAlongTheOptimizedTrajectory) {
  Eigen::RowVectorXd input_map(2);
  input_map << 1.0, 0.5;
  auto problem = swingUpProblem(input_map);
  auto coupling = std::make_shared<CouplingConstraint>();
  problem->addProjectedEquality("coupling", coupling);
  DdpSolver solver(problem, swingUpSettings());
  Matrix u_guess = Matrix::Zero(2, 60);
  u_guess.row(0).setConstant(0.3);  // violates the equality at the start
  const SolverResult& result = solver.solve(0.0, Vector::Zero(2), u_guess);
  ASSERT_EQ(result.status, SolverStatus::kConverged) << result.message;
  double worst = 0.0;
  Vector g(1);
  const std::unique_ptr<TermData> data = coupling->createData();
  for (int n = 0; n < 60; ++n) {
    coupling->value(solver.times()(n), solver.states().col(n), solver.inputs().col(n), *data, g);
    worst = std::max(worst, std::abs(g(0)));
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_NEAR(solver.states()(0, 60), kPi, 0.1);
}

TEST(ProjectedEquality, StateOnlyConstraintIsReportedAsRankDeficient) {
  auto problem = swingUpProblem(Eigen::RowVectorXd::Ones(1));
  Matrix C(1, 2);
  C << 1.0, 0.0;
  problem->addProjectedEquality("angle_lock",
                                std::make_shared<LinearStateInputConstraint>(
                                    C, Matrix::Zero(1, 1), Vector::Constant(1, -1.0)),
                                Activity::between(1.0, 2.0));
  DdpSolver solver(problem, swingUpSettings());
  const SolverResult& result = solver.solve(0.0, Vector::Zero(2), Matrix::Zero(1, 60));
  EXPECT_EQ(result.status, SolverStatus::kRankDeficientConstraint);
  EXPECT_FALSE(result.policy_valid);
  EXPECT_NE(result.message.find("'angle_lock'"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("full row rank"), std::string::npos) << result.message;
  EXPECT_NE(result.message.find("node 39"), std::string::npos) << result.message;  // t = 1.95 s
}

TEST(AugmentedLagrangian, StateOnlyEqualityIsSatisfied) {
  // The angle must pass through pi/2 during [1.0, 1.25): infeasible for projection, fine for AL.
  auto problem = swingUpProblem(Eigen::RowVectorXd::Ones(1));
  Matrix C(1, 2);
  C << 1.0, 0.0;
  problem->addAugmentedLagrangianEquality("angle_waypoint",
                                          std::make_shared<LinearStateInputConstraint>(
                                              C, Matrix::Zero(1, 1), Vector::Constant(1, -kPi / 2)),
                                          1e5, Activity::between(1.0, 1.25));
  SolverSettings settings = swingUpSettings();
  settings.max_iterations = 200;
  settings.constraint_tolerance = 1e-5;
  DdpSolver solver(problem, settings);
  const SolverResult& result = solver.solve(0.0, Vector::Zero(2), Matrix::Zero(1, 60));
  // (Penalty: the multiplier error contracts by ~1 / (1 + rho dt G H^-1 G') per iteration.)
  ASSERT_EQ(result.status, SolverStatus::kConverged) << result.message;
  for (int n = 20; n < 25; ++n) EXPECT_NEAR(solver.states()(0, n), kPi / 2, 1e-5) << n;
  EXPECT_LT(result.max_equality_violation, settings.constraint_tolerance);
  EXPECT_GT(std::abs(solver.multipliers()(0, 22)), 1e-3);  // the multipliers carry the force
}

TEST(Solver, NonFiniteInitialRolloutIsReportedNotPropagated) {
  DdpSolver solver(swingUpProblem(Eigen::RowVectorXd::Ones(1)), swingUpSettings());
  Matrix u_guess = Matrix::Zero(1, 60);
  u_guess(0, 10) = std::numeric_limits<double>::quiet_NaN();
  const SolverResult& result = solver.solve(0.0, Vector::Zero(2), u_guess);
  EXPECT_EQ(result.status, SolverStatus::kNonFinite);
  EXPECT_FALSE(result.policy_valid);
  EXPECT_NE(result.message.find("not finite"), std::string::npos);
}

TEST(Solver, SettingsErrorsNameTheField) {
  SolverSettings settings;
  settings.num_nodes = 0;
  try {
    settings.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("num_nodes must be >= 1 (got 0)"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tether
