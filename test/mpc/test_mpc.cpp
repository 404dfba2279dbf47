// MPC: warm start by shifting, determinism, lockstep latency and records, real-time thread, and
// the allocation-free hot path of a real-time iteration.

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "robot_server/mpc/mpc_runner.hpp"
#include "test/ocp/test_systems.hpp"
#include "test/util/allocation_counter.hpp"

namespace tether {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kN = 60;

std::shared_ptr<OptimalControlProblem> pendulumProblem() {
  auto system =
      std::make_shared<DiscretizedSystem>(std::make_shared<test::Pendulum>(), Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  Vector upright(2);
  upright << kPi, 0.0;
  problem->addStageCost("upright",
                        std::make_shared<QuadraticStageCost>(
                            Vector(Eigen::Vector2d(1.0, 0.1)).asDiagonal().toDenseMatrix(),
                            Matrix::Identity(1, 1) * 0.05, upright, Vector::Zero(1)));
  problem->addTerminalCost(
      "upright_final",
      std::make_shared<QuadraticTerminalCost>(
          Vector(Eigen::Vector2d(200.0, 20.0)).asDiagonal().toDenseMatrix(), upright));
  return problem;
}

MpcSettings pendulumSettings(int threads) {
  MpcSettings settings;
  settings.solver.horizon = 3.0;
  settings.solver.num_nodes = kN;
  settings.solver.max_iterations = 100;
  settings.solver.num_threads = threads;
  settings.cold_start_iterations = 100;
  settings.iterations_per_call = 1;
  return settings;
}

TEST(MpcWarmStart, ShiftedSolutionReproducesThePreviousPlanOnTheOverlap) {
  RealTimeIterationMpc mpc(pendulumProblem(), pendulumSettings(2), Matrix::Zero(1, kN));
  mpc.update(0.0, Vector::Zero(2));
  ASSERT_TRUE(mpc.hasPlan());
  const FeedbackPolicy plan = mpc.plan();
  const int shift = 5;
  const double t1 = plan.times()(shift);
  mpc.warmStart(t1, plan.nominalStates().col(shift));
  const DdpSolver& solver = mpc.solver();
  for (int n = 0; n + shift <= kN; ++n) {
    EXPECT_LT((solver.states().col(n) - plan.nominalStates().col(n + shift)).cwiseAbs().maxCoeff(),
              1e-9)
        << "node " << n;
    if (n + shift < kN) {
      EXPECT_LT(
          (solver.inputs().col(n) - plan.nominalInputs().col(n + shift)).cwiseAbs().maxCoeff(),
          1e-9)
          << "node " << n;
    }
  }
  // Beyond the old horizon the warm start holds the last input and gain.
  EXPECT_LT((solver.inputs().col(kN - 1) -
             (plan.nominalInputs().col(kN) +
              plan.gain(kN) * (solver.states().col(kN - 1) - plan.nominalStates().col(kN))))
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
  // Off the plan, the warm start is the closed-loop response: u_0 = u_bar + K dx.
  Vector x_off = plan.nominalStates().col(shift);
  x_off(1) += 0.1;
  mpc.warmStart(t1, x_off);
  Vector u_expected(1);
  plan.evaluate(t1, x_off, u_expected);
  EXPECT_NEAR(mpc.solver().inputs()(0, 0), u_expected(0), 1e-12);
  EXPECT_GT(std::abs(u_expected(0) - plan.nominalInputs()(0, shift)), 1e-3);
}

/// Closes the loop in lockstep: the pendulum integrated under the newest visible policy.
struct LockstepRun {
  std::vector<FeedbackPolicy> published;
  std::vector<MpcCallRecord> records;
};

LockstepRun runLockstep(int threads, int calls) {
  SimClock clock(0);
  MpcSettings settings = pendulumSettings(threads);
  settings.emulated_latency = secondsToNs(0.014);
  MpcRunner runner(pendulumProblem(), settings, Matrix::Zero(1, kN), clock, ClockMode::kLockstep);
  const DiscretizedSystem plant(std::make_shared<test::Pendulum>(), Integrator::kRk4);
  auto plant_data = plant.createData();
  Vector x = Vector::Zero(2), u = Vector::Zero(1), next(2);
  LockstepRun run;
  const double tick = 0.002;  // WBC rate 500 Hz; an MPC call every 10 ticks
  for (int i = 0; i < calls * 10; ++i) {
    const double t = nsToSeconds(clock.now());
    if (i % 10 == 0) runner.trigger(t, x);
    runner.publishDue();
    if (runner.policyBuffer().update()) run.published.push_back(runner.policyBuffer().read());
    if (runner.policyBuffer().hasValue()) runner.policyBuffer().read().evaluate(t, x, u);
    plant.step(t, tick, x, u, plant_data.get(), next);
    x = next;
    clock.advance(secondsToNs(tick));
  }
  run.records = runner.records();
  return run;
}

/// A point mass whose actuator model is defined only within |u| <= 100, driven home.
std::shared_ptr<OptimalControlProblem> boundedActuatorProblem() {
  auto system = std::make_shared<DiscretizedSystem>(std::make_shared<test::DoubleIntegrator>(100.0),
                                                    Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  problem->addStageCost("home",
                        std::make_shared<QuadraticStageCost>(
                            Vector(Eigen::Vector2d(10.0, 1.0)).asDiagonal().toDenseMatrix(),
                            Matrix::Identity(1, 1) * 0.01, Vector::Zero(2), Vector::Zero(1)));
  problem->addTerminalCost(
      "home_final",
      std::make_shared<QuadraticTerminalCost>(
          Vector(Eigen::Vector2d(100.0, 10.0)).asDiagonal().toDenseMatrix(), Vector::Zero(2)));
  return problem;
}

TEST(MpcRecovery, AFailedWarmStartRestartsFromTheMeasuredStateAndRecovers) {
  MpcSettings settings = pendulumSettings(1);
  settings.cold_start_iterations = 30;
  RealTimeIterationMpc mpc(boundedActuatorProblem(), settings, Matrix::Zero(1, kN));
  Vector x(2);
  x << 0.1, 0.0;
  ASSERT_TRUE(mpc.update(0.0, x).policy_valid);
  // Far from the plan: its feedback u_bar + K dx asks the actuator beyond its range, the warm
  // start's rollout is not finite, and without a restart the call would give nothing.
  x << 50.0, 0.0;
  mpc.warmStart(0.01, x);
  ASSERT_FALSE(mpc.solver().states().allFinite());
  const SolverResult& recovered = mpc.update(0.01, x);
  EXPECT_TRUE(recovered.policy_valid);
  EXPECT_EQ(mpc.restarts(), 1u);
  EXPECT_EQ(mpc.recoveries(), 1u);
  EXPECT_NE(mpc.restartReason().find("is not finite"), std::string::npos) << mpc.restartReason();
  // The new plan starts at the measured state and heads home within the actuator's range.
  EXPECT_EQ(mpc.plan().nominalStates()(0, 0), 50.0);
  EXPECT_LT(mpc.plan().nominalStates()(0, kN), 50.0);
  EXPECT_LE(mpc.plan().nominalInputs().cwiseAbs().maxCoeff(), 100.0);
  // A state nothing can be solved from: the restart fails too, the plan is dropped ...
  x << std::numeric_limits<double>::quiet_NaN(), 0.0;
  EXPECT_FALSE(mpc.update(0.02, x).policy_valid);
  EXPECT_EQ(mpc.restarts(), 2u);
  EXPECT_EQ(mpc.recoveries(), 1u);
  EXPECT_FALSE(mpc.hasPlan());
  // ... and the next good state is a cold start (no restart counted), which solves.
  x << 0.2, 0.0;
  EXPECT_TRUE(mpc.update(0.03, x).policy_valid);
  EXPECT_EQ(mpc.restarts(), 2u);
  EXPECT_TRUE(mpc.hasPlan());
}

TEST(MpcRecovery, TheRunnerCountsRestartsAndMarksTheirRecords) {
  SimClock clock(0);
  MpcSettings settings = pendulumSettings(1);
  MpcRunner runner(boundedActuatorProblem(), settings, Matrix::Zero(1, kN), clock,
                   ClockMode::kLockstep);
  Vector x(2);
  x << 0.1, 0.0;
  runner.trigger(0.0, x);
  clock.advance(secondsToNs(0.01));
  x << 50.0, 0.0;
  runner.trigger(0.01, x);
  EXPECT_EQ(runner.numCalls(), 2u);
  EXPECT_EQ(runner.numRestarts(), 1u);
  EXPECT_EQ(runner.numRecoveries(), 1u);
  EXPECT_EQ(runner.numFailures(), 0u);
  EXPECT_EQ(runner.numPublished(), 2u);
  const std::vector<MpcCallRecord> records = runner.records();
  ASSERT_EQ(records.size(), 2u);
  EXPECT_FALSE(records[0].restarted);
  EXPECT_TRUE(records[1].restarted);
}

TEST(MpcDeterminism, SameInputsGiveBitIdenticalPolicies) {
  const LockstepRun a = runLockstep(1, 8);
  const LockstepRun b = runLockstep(2, 8);
  const LockstepRun c = runLockstep(2, 8);
  ASSERT_EQ(a.published.size(), 8u);
  ASSERT_EQ(b.published.size(), a.published.size());
  ASSERT_EQ(c.published.size(), a.published.size());
  for (std::size_t i = 0; i < a.published.size(); ++i) {
    for (const LockstepRun* other : {&b, &c}) {
      const FeedbackPolicy& p = other->published[i];
      EXPECT_TRUE(p.times() == a.published[i].times()) << i;
      EXPECT_TRUE(p.nominalStates() == a.published[i].nominalStates()) << i;
      EXPECT_TRUE(p.nominalInputs() == a.published[i].nominalInputs()) << i;
      EXPECT_TRUE(p.gains() == a.published[i].gains()) << i;
    }
  }
  // The loop did something: the pendulum rose.
  EXPECT_GT(a.published.back().nominalStates()(0, 0), 0.1);
}

TEST(MpcLockstep, PolicyBecomesVisibleAfterTheEmulatedLatency) {
  SimClock clock(0);
  MpcSettings settings = pendulumSettings(2);
  settings.emulated_latency = secondsToNs(0.014);
  MpcRunner runner(pendulumProblem(), settings, Matrix::Zero(1, kN), clock, ClockMode::kLockstep);
  auto& buffer = runner.policyBuffer();
  runner.trigger(0.0, Vector::Zero(2));
  EXPECT_TRUE(runner.hasPending());
  EXPECT_FALSE(buffer.update());
  clock.advance(secondsToNs(0.013));
  EXPECT_FALSE(runner.publishDue());
  EXPECT_FALSE(buffer.update());
  clock.advance(secondsToNs(0.001));
  EXPECT_TRUE(runner.publishDue());
  ASSERT_TRUE(buffer.update());
  EXPECT_EQ(buffer.read().stamp(), 0.0);
  clock.set(secondsToNs(0.020));
  Vector x(2);
  buffer.read().nominalState(0.020, x);
  runner.trigger(0.020, x);
  EXPECT_FALSE(buffer.update());
  clock.set(secondsToNs(0.034));
  EXPECT_TRUE(runner.publishDue());
  ASSERT_TRUE(buffer.update());
  EXPECT_EQ(buffer.read().stamp(), 0.020);
  EXPECT_EQ(runner.numPublished(), 2u);

  const std::vector<MpcCallRecord> records = runner.records();
  ASSERT_EQ(records.size(), 2u);
  EXPECT_GT(records[0].iterations, 1);  // cold start
  EXPECT_EQ(records[1].iterations, 1);  // real-time iteration
  EXPECT_TRUE(records[0].published && records[1].published);
  EXPECT_NEAR(records[0].publish_time, 0.014, 1e-9);
  EXPECT_TRUE(std::isnan(records[0].replaced_policy_age));
  EXPECT_NEAR(records[1].publish_time, 0.034, 1e-9);
  EXPECT_NEAR(records[1].replaced_policy_age, 0.034, 1e-9);
  EXPECT_GT(records[1].solve_time, 0.0);
  EXPECT_LT(records[1].cost, records[0].cost * 2.0);
  EXPECT_GE(records[1].constraint_violation, 0.0);
}

TEST(MpcRealTime, ThreadPublishesTheSamePolicyAsALockstepSolve) {
  SteadyClock steady;
  MpcRunner realtime(pendulumProblem(), pendulumSettings(2), Matrix::Zero(1, kN), steady,
                     ClockMode::kRealTime);
  SimClock sim(0);
  MpcRunner lockstep(pendulumProblem(), pendulumSettings(2), Matrix::Zero(1, kN), sim,
                     ClockMode::kLockstep);
  Vector x0(2);
  x0 << 0.2, -0.1;
  realtime.start();
  realtime.setObservation(0.5, x0);
  lockstep.trigger(0.5, x0);
  ASSERT_TRUE(lockstep.policyBuffer().update());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!realtime.policyBuffer().update() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  realtime.stop();
  ASSERT_EQ(realtime.numPublished(), 1u);
  const FeedbackPolicy& a = realtime.policyBuffer().read();
  const FeedbackPolicy& b = lockstep.policyBuffer().read();
  EXPECT_EQ(a.stamp(), 0.5);
  EXPECT_TRUE(a.nominalStates() == b.nominalStates());
  EXPECT_TRUE(a.gains() == b.gains());
  EXPECT_EQ(realtime.records().size(), 1u);
}

TEST(MpcHotPath, RealTimeIterationAllocatesNothing) {
  // Dense 12-state, 6-input system, a relaxed-barrier bound, a projected equality (always active:
  // the QR workspaces keep their size) and an augmented Lagrangian term switching on and off.
  const int nx = 12, nu = 6, N = 40;
  auto system = std::make_shared<DiscretizedSystem>(
      std::make_shared<test::DenseTanhSystem>(nx, nu, 5), Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  problem->addStageCost("track", std::make_shared<QuadraticStageCost>(
                                     Matrix::Identity(nx, nx), Matrix::Identity(nu, nu) * 0.1,
                                     Vector::Constant(nx, 0.5), Vector::Zero(nu)));
  problem->addTerminalCost("final",
                           std::make_shared<QuadraticTerminalCost>(Matrix::Identity(nx, nx) * 10.0,
                                                                   Vector::Constant(nx, 0.5)));
  problem->addInequality("bound",
                         std::make_shared<LinearStateInputConstraint>(
                             -Matrix::Identity(nu, nx), Matrix::Zero(nu, nu), Vector::Ones(nu)),
                         RelaxedBarrier{1e-2, 1e-2});
  problem->addProjectedEquality(
      "input_coupling",
      std::make_shared<LinearStateInputConstraint>(test::randomMatrix(2, nx, 8) * 0.1,
                                                   test::randomMatrix(2, nu, 9), Vector::Zero(2)));
  problem->addAugmentedLagrangianEquality(
      "sum",
      std::make_shared<LinearStateInputConstraint>(Matrix::Zero(1, nx), Matrix::Ones(1, nu),
                                                   Vector::Constant(1, -0.2)),
      10.0, Activity::between(0.2, 0.6));
  MpcSettings settings;
  settings.solver.num_nodes = N;
  settings.solver.horizon = 1.0;
  settings.solver.num_threads = 2;
  settings.cold_start_iterations = 5;
  RealTimeIterationMpc mpc(problem, settings, Matrix::Zero(nu, N));
  Vector x = Vector::Zero(nx);
  mpc.update(0.0, x);
  mpc.update(0.025, x);
  ASSERT_TRUE(mpc.hasPlan());
  const std::size_t before = test::allocationCount();
  for (int i = 2; i < 6; ++i) mpc.update(0.025 * i, x);
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(mpc.solver().result().policy_valid);
}

}  // namespace
}  // namespace tether
