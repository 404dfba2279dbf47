// The legged manipulator's kinematic-centroidal teleoperation MPC: the model's exact derivatives
// against central finite differences, constraints and costs likewise, the standing equilibrium,
// and the self-collision constraint with a target inside the LiDAR cage.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "robot_server/ocp/ddp_solver.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_policy.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

const LeggedOcp& leggedOcp() {
  static const LeggedOcp ocp =
      buildLeggedOcp(test::quadrupedSetup(), LeggedTaskSettings{}, ControllerMode::kAugmented);
  return ocp;
}

/// A random state near the nominal pose with nonzero momentum, and a random input.
void randomStateInput(std::mt19937& rng, Vector& x, Vector& u) {
  const LeggedOcp& l = leggedOcp();
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  x.resize(l.ocp.layout.stateDim());
  x.setZero();
  x.head(30) = l.ocp.x_nominal;
  for (int i = 0; i < 6; ++i) x(i) += 5.0 * uni(rng);   // momentum
  for (int i = 6; i < 30; ++i) x(i) += 0.2 * uni(rng);  // pose and joints
  for (int i = 30; i < 36; ++i) x(i) = 0.3 * uni(rng);  // target
  u = l.ocp.u_nominal;
  for (int i = 0; i < 12; ++i) u(i) += 20.0 * uni(rng);
  for (int i = 12; i < 30; ++i) u(i) += 0.5 * uni(rng);
}

TEST(CentroidalModel, MomentumConfigurationDerivativeMatchesFiniteDifferences) {
  const RobotModel& model = leggedOcp().info.model->model();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  RobotData data(model);
  for (int trial = 0; trial < 3; ++trial) {
    Vector q = model.nominal_configuration, v(model.nv);
    for (int i = 0; i < model.nq; ++i) q(i) += 0.3 * uni(rng);
    for (int i = 0; i < model.nv; ++i) v(i) = uni(rng);
    ccrba(model, data, q, data.zero_nv);
    Matrix analytic(6, model.nv);
    centroidalMomentumConfigurationDerivative(model, data, v, analytic);
    auto h_of_q = [&](const Vector& qq) {
      RobotData d(model);
      ccrba(model, d, qq, v);
      return Vector(d.centroidal_momentum);
    };
    const Matrix fd = test::centralJacobian(h_of_q, q);
    EXPECT_LT((analytic - fd).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, fd.norm()));
    EXPECT_GT(fd.norm(), 1.0);  // the derivative is not trivially zero
  }
}

TEST(CentroidalModel, FlowAndLinearizationMatchFiniteDifferences) {
  const LeggedOcp& l = leggedOcp();
  const CentroidalSystem system(l.info);
  const std::unique_ptr<SystemData> system_data = system.createData();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 4; ++trial) {
    Vector x, u;
    randomStateInput(rng, x, u);
    const Vector xs = x.head(30);
    Vector dxdt(30);
    Matrix A(30, 30), B(30, 30);
    system.linearize(0.0, xs, u, system_data.get(), dxdt, A, B);
    // The flow itself: dq_b/dt reproduces h_com through A(q) v, dh/dt sums the forces.
    const RobotModel& model = l.info.model->model();
    RobotData data(model);
    Vector v(model.nv);
    v << dxdt.segment(6, 6), u.tail(18);
    ccrba(model, data, Vector(xs.tail(24)), v);
    EXPECT_LT((data.centroidal_momentum - xs.head(6)).norm(), 1e-9);
    Eigen::Vector3d f_sum = l.info.mass * model.gravity_world;
    for (int i = 0; i < 4; ++i) f_sum += u.segment<3>(3 * i);
    EXPECT_LT((dxdt.head(3) - f_sum).norm(), 1e-9);
    Matrix AB(30, 60);
    AB << A, B;
    const Matrix fd = test::continuousJacobian(system, 0.0, xs, u);
    EXPECT_LT((AB - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << "trial " << trial;
  }
}

TEST(LeggedTeleop, ConstraintAndCostLinearizationsMatchFiniteDifferences) {
  const OptimalControlProblem& problem = *leggedOcp().ocp.problem;
  std::mt19937 rng(9);
  for (int trial = 0; trial < 3; ++trial) {
    Vector x, u;
    randomStateInput(rng, x, u);
    for (const EqualityTerm& eq : problem.equalities()) {
      const Matrix J = test::analyticConstraintJacobian(*eq.term, 0.0, x, u);
      const Matrix fd = test::constraintJacobian(*eq.term, 0.0, x, u);
      EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << eq.name;
    }
    for (const InequalityTerm& in : problem.inequalities()) {
      const Matrix J = test::analyticConstraintJacobian(*in.term, 0.0, x, u);
      const Matrix fd = test::constraintJacobian(*in.term, 0.0, x, u);
      EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << in.name;
    }
    for (const StageCostTerm& c : problem.stageCosts()) {
      QuadraticModel model(problem.stateDim(), problem.inputDim());
      c.term->addQuadraticApproximation(0.0, x, u, 1.0, *c.term->createData(), model);
      Vector grad(problem.stateDim() + problem.inputDim());
      grad << model.dx, model.du;
      const Vector fd = test::costGradient(*c.term, 0.0, x, u);
      EXPECT_LT((grad - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.norm())) << c.name;
    }
  }
}

void expectSameNode(const LqNode& a, const LqNode& b, const char* what) {
  EXPECT_EQ(a.A, b.A) << what;
  EXPECT_EQ(a.B, b.B) << what;
  EXPECT_EQ(a.cost.value, b.cost.value) << what;
  EXPECT_EQ(a.cost.dx, b.cost.dx) << what;
  EXPECT_EQ(a.cost.du, b.cost.du) << what;
  EXPECT_EQ(a.cost.dxx, b.cost.dxx) << what;
  EXPECT_EQ(a.cost.duu, b.cost.duu) << what;
  EXPECT_EQ(a.cost.dux, b.cost.dux) << what;
  ASSERT_EQ(a.num_projected, b.num_projected) << what;
  EXPECT_EQ(a.C.topRows(a.num_projected), b.C.topRows(b.num_projected)) << what;
  EXPECT_EQ(a.D.topRows(a.num_projected), b.D.topRows(b.num_projected)) << what;
  EXPECT_EQ(a.e.head(a.num_projected), b.e.head(b.num_projected)) << what;
}

TEST(LeggedTeleop, TwoWorkersDataInterleavedGiveEachNodesFreshLqModel) {
  // Two workers' ProblemData (each its own RobotWorkspace: kinematics and centroidal quantities
  // shared by the dynamics and the terms) approximating two different nodes in turn give, bit for
  // bit, what a freshly made ProblemData gives at each node alone.
  const OptimalControlProblem& problem = *leggedOcp().ocp.problem;
  std::mt19937 rng(13);
  Vector xa, ua, xb, ub;
  randomStateInput(rng, xa, ua);
  randomStateInput(rng, xb, ub);
  const Vector multipliers = Vector::Zero(problem.multiplierRows());
  const int nx = problem.stateDim(), nu = problem.inputDim(), np = problem.projectedRows();
  const double dt = 0.02;
  LqNode fresh_a(nx, nu, np), fresh_b(nx, nu, np);
  {
    ProblemData fresh(problem);
    approximateStage(problem, fresh, 0.0, dt, xa, ua, multipliers, fresh_a);
  }
  {
    ProblemData fresh(problem);
    approximateStage(problem, fresh, 0.0, dt, xb, ub, multipliers, fresh_b);
  }
  ASSERT_GT((fresh_a.A - fresh_b.A).cwiseAbs().maxCoeff(), 1e-6);
  ProblemData worker_a(problem), worker_b(problem);
  ASSERT_NE(worker_a.shared.get(), worker_b.shared.get());
  for (int round = 0; round < 2; ++round) {
    LqNode node_a(nx, nu, np), node_b(nx, nu, np);
    approximateStage(problem, worker_a, 0.0, dt, xa, ua, multipliers, node_a);
    approximateStage(problem, worker_b, 0.0, dt, xb, ub, multipliers, node_b);
    expectSameNode(node_a, fresh_a, "a");
    expectSameNode(node_b, fresh_b, "b");
    StageValue value_a, value_b, fresh_value_b;
    Vector x_next_a(nx), x_next_b(nx), fresh_next_b(nx);
    evaluateStage(problem, worker_b, 0.0, dt, xb, ub, multipliers, x_next_b, value_b);
    evaluateStage(problem, worker_a, 0.0, dt, xa, ua, multipliers, x_next_a, value_a);
    ProblemData fresh(problem);
    evaluateStage(problem, fresh, 0.0, dt, xb, ub, multipliers, fresh_next_b, fresh_value_b);
    EXPECT_EQ(x_next_b, fresh_next_b);
    EXPECT_EQ(value_b.cost, fresh_value_b.cost);
    EXPECT_EQ(value_b.barrier, fresh_value_b.barrier);
    EXPECT_EQ(value_b.projected_sq, fresh_value_b.projected_sq);
  }
}

TEST(LeggedTeleop, SignedDistancesMatchGeometry) {
  const BaseCylinder cage{Eigen::Vector3d(-0.22, 0.0, 0.135), 0.08, 0.06};
  Eigen::Vector3d grad;
  EXPECT_NEAR(signedDistance(cage, Eigen::Vector3d(-0.22, 0.0, 0.135 + 0.16), &grad), 0.10, 1e-12);
  EXPECT_LT((grad - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_NEAR(signedDistance(cage, Eigen::Vector3d(-0.22 + 0.03, 0.04, 0.135), &grad), -0.03,
              1e-12);  // inside: nearest the mantle (0.08 - 0.05) rather than the caps (0.06)
  EXPECT_NEAR(signedDistance(cage, Eigen::Vector3d(-0.22 + 0.11, 0.0, 0.135 + 0.10), &grad), 0.05,
              1e-12);  // beyond the rim: hypot(0.03, 0.04)
  const BaseBox box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.15, 0.075)};
  EXPECT_NEAR(signedDistance(box, Eigen::Vector3d(0.0, 0.0, 0.2), &grad), 0.125, 1e-12);
  EXPECT_NEAR(signedDistance(box, Eigen::Vector3d(0.33, 0.19, 0.0), &grad), 0.05, 1e-12);
  EXPECT_NEAR(signedDistance(box, Eigen::Vector3d(0.25, 0.0, 0.0), &grad), -0.05, 1e-12);
}

SolverSettings leggedSettings(int iterations) {
  SolverSettings s;
  s.horizon = 1.0;
  s.num_nodes = 50;
  s.max_iterations = iterations;
  s.num_threads = 2;
  s.merit_tolerance = 1e-10;
  return s;
}

TEST(LeggedTeleop, StandingEquilibriumHoldsThePoseWithForcesBalancingTheWeight) {
  const LeggedOcp& l = leggedOcp();
  const TeleopOcp& ocp = l.ocp;
  const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal);
  Vector x0(ocp.layout.stateDim());
  x0 << ocp.x_nominal, x_d, Eigen::Vector3d::Zero();
  DdpSolver solver(ocp.problem, leggedSettings(30));
  const SolverResult& result = solver.solve(0.0, x0, ocp.coldStartInputs(50));
  ASSERT_TRUE(result.ok()) << result.message;
  const double weight = -l.info.mass * l.info.model->model().gravity_world.z();
  const double mu = test::quadrupedSetup().profile().friction;
  for (int n = 0; n < solver.numNodes(); ++n) {
    const Vector& xn = solver.states().col(n);
    const auto un = solver.inputs().col(n);
    // The base stays put; the arm may settle a little in its null space under the barriers'
    // interior push (the wrist away from the base box) while the end-effector stays on target.
    EXPECT_LT((xn.segment(6, 6) - ocp.x_nominal.segment(6, 6)).cwiseAbs().maxCoeff(), 2e-3)
        << "node " << n;
    EXPECT_LT(xn.head(6).cwiseAbs().maxCoeff(), 0.05) << "node " << n;  // kg m/s, of 50 kg
    EXPECT_LT((xn.segment(12, 18) - ocp.x_nominal.segment(12, 18)).cwiseAbs().maxCoeff(), 0.02)
        << "node " << n;
    EXPECT_LT((ocp.eePosition(xn.head(30)) - x_d).norm(), 2e-3) << "node " << n;
    Eigen::Vector3d f_sum = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d f = un.segment<3>(3 * i);
      f_sum += f;
      EXPECT_GT(f.z(), 0.0);
      EXPECT_LE(std::hypot(f.x(), f.y()), mu * f.z()) << "node " << n << " foot " << i;
    }
    EXPECT_NEAR(f_sum.z(), weight, 1e-3 * weight) << "node " << n;
    EXPECT_LT(f_sum.head<2>().norm(), 1e-3 * weight) << "node " << n;
  }
  // The gravity-compensating guess is itself balanced: no torque about the CoM.
  CentroidalModelCache cache(l.info);
  cache.update(ocp.x_nominal, ocp.u_nominal, false);
  EXPECT_LT(cache.momentumRate().norm(), 1e-9);
}

TEST(LeggedTeleop, OpenLoopPlanKeepsClearOfTheCageForATargetInsideIt) {
  const LeggedOcp& l = leggedOcp();
  const TeleopOcp& ocp = l.ocp;
  const RobotModel& model = ocp.model->model();
  KinematicsCache kin(model);
  kin.update(model.nominal_configuration);
  const Eigen::Vector3d cage_center = kin.placement(model.frameIndex("lidar_cage")).translation;
  Vector x0(ocp.layout.stateDim());
  x0 << ocp.x_nominal, cage_center, Eigen::Vector3d::Zero();
  DdpSolver solver(ocp.problem, leggedSettings(40));
  const SolverResult& result = solver.solve(0.0, x0, ocp.coldStartInputs(50));
  ASSERT_TRUE(result.policy_valid) << result.message;
  // Open-loop rollout of the optimized inputs through the dynamics.
  const DiscreteSystem& dynamics = ocp.problem->dynamics();
  Vector x = x0;
  const double min_clearance = test::rolloutMinCageDistance(dynamics, solver, *l.self_collision, x);
  EXPECT_GE(min_clearance, 0.0);
  // The end-effector did move towards the target: it is pulled to the cage, not left in place.
  const double start = (ocp.eePosition(ocp.x_nominal) - cage_center).norm();
  const double end = (ocp.eePosition(x.head(30)) - cage_center).norm();
  EXPECT_LT(end, start - 0.1);
}

}  // namespace
}  // namespace tether
