// The legged manipulator's MPC as the robot runs it: K_aug against a re-solve after a small target
// step, and the allocation-free hot path (real-time iteration with every model term, and the
// whole-body controller's policy evaluation in each mode).

#include <gtest/gtest.h>

#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/ocp/ddp_solver.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_policy.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"
#include "test/util/allocation_counter.hpp"

namespace tether {
namespace {

const LeggedOcp& leggedOcp() {
  static const LeggedOcp ocp =
      buildLeggedOcp(loadRobotSetup("deploy/robots/quadruped_manipulator.urdf", ""),
                     LeggedTaskSettings{}, ControllerMode::kAugmented);
  return ocp;
}

Vector augmentedState(const TeleopOcp& ocp, const Eigen::Vector3d& x_d,
                      const Eigen::Vector3d& v_d) {
  Vector x(ocp.layout.stateDim());
  x << ocp.x_nominal, x_d, v_d;
  return x;
}

SolverSettings convergedSettings(int threads) {
  SolverSettings s;
  s.horizon = 1.0;
  s.num_nodes = 50;
  s.max_iterations = 60;
  s.num_threads = threads;
  s.merit_tolerance = 1e-12;
  return s;
}

TEST(LeggedTeleopMpc, KaugPredictsTheReSolvedFirstInputToFirstOrder) {
  const TeleopOcp& ocp = leggedOcp().ocp;
  const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal) + Eigen::Vector3d(0.05, 0.02, -0.03);
  const Eigen::Vector3d v_d(0.1, 0.0, 0.05);
  DdpSolver solver(ocp.problem, convergedSettings(2));
  ASSERT_TRUE(solver.solve(0.0, augmentedState(ocp, x_d, v_d), ocp.coldStartInputs(50)).ok());
  FeedbackPolicy policy;
  solver.fillPolicy(policy);
  const Vector u_bar = policy.nominalInputs().col(0);
  TeleopPolicyEvaluator evaluator(ControllerMode::kAugmented, ocp.layout);
  const Eigen::Vector3d step_xd(1.0, -0.5, 0.7), step_vd(-0.5, 1.0, 0.3);
  const double eps = 2e-3;
  const Eigen::Vector3d x_d_new = x_d + eps * step_xd, v_d_new = v_d + eps * step_vd;
  Vector u_pred(ocp.problem->inputDim());
  Vector x_aug(ocp.layout.stateDim());
  evaluator.observation(ocp.x_nominal, {x_d_new, v_d_new}, x_aug);
  evaluator.evaluate(policy, policy.locate(0.0), x_aug, u_pred);
  DdpSolver resolve(ocp.problem, convergedSettings(2));
  ASSERT_TRUE(resolve.solve(0.0, augmentedState(ocp, x_d_new, v_d_new), policy).ok());
  const Vector u_true = resolve.inputs().col(0);
  // Joint velocities (the arm's reaction) and forces, each against its own change.
  const Vector dv_true = (u_true - u_bar).tail(18), dv_pred = (u_pred - u_bar).tail(18);
  const Vector df_true = (u_true - u_bar).head(12), df_pred = (u_pred - u_bar).head(12);
  EXPECT_GT(dv_true.norm(), 1e-3);
  EXPECT_LT((dv_pred - dv_true).norm(), 0.1 * dv_true.norm());
  // The forces barely change (the step moves the arm, not the body): absolute, 1e-4 of the weight.
  EXPECT_LT((df_pred - df_true).norm(), 0.05);
}

TEST(LeggedTeleopMpc, RealTimeIterationAndPolicyEvaluationAllocateNothing) {
  const TeleopOcp& ocp = leggedOcp().ocp;
  MpcSettings settings;
  settings.solver = convergedSettings(1);  // one thread: the counter sees this thread only
  settings.iterations_per_call = 1;
  settings.cold_start_iterations = 5;
  RealTimeIterationMpc mpc(ocp.problem, settings, ocp.coldStartInputs(50));
  const Eigen::Vector3d x_d0 = ocp.eePosition(ocp.x_nominal);
  Vector x = augmentedState(ocp, x_d0, Eigen::Vector3d(0.1, 0.0, 0.0));
  mpc.update(0.0, x);
  mpc.update(0.015, x);
  ASSERT_TRUE(mpc.hasPlan());
  TeleopPolicyEvaluator augmented(ControllerMode::kAugmented, ocp.layout);
  TeleopPolicyEvaluator full(ControllerMode::kFullFeedback, ocp.layout);
  Vector u(ocp.problem->inputDim());
  const Vector x_robot = ocp.x_nominal;
  const Eigen::Vector3d v_d(0.1, 0.0, 0.0);
  Vector x_aug(ocp.layout.stateDim());
  const std::size_t before = test::allocationCount();
  for (int i = 2; i < 5; ++i) {
    x.segment<3>(ocp.layout.xdOffset()) = x_d0 + Eigen::Vector3d(0.0015 * i, 0.0, 0.0);
    mpc.update(0.015 * i, x);
    for (int tick = 0; tick < 4; ++tick) {
      const double t = 0.015 * i + 0.0025 * tick;
      const TargetState target(x.segment<3>(ocp.layout.xdOffset()), v_d);
      const PolicyPoint at = mpc.plan().locate(t);
      augmented.observation(x_robot, target, x_aug);
      augmented.evaluate(mpc.plan(), at, x_aug, u);
      full.observation(x_robot, target, x_aug);
      full.evaluate(mpc.plan(), at, x_aug, u);
    }
  }
  EXPECT_EQ(test::allocationCount() - before, 0u);
  EXPECT_TRUE(mpc.solver().result().policy_valid);
}

}  // namespace
}  // namespace tether
