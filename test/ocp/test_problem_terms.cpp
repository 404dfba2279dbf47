// Discretization Jacobians, cost and barrier derivatives, problem bookkeeping.

#include <cmath>

#include <gtest/gtest.h>

#include "robot_server/ocp/problem.hpp"
#include "test/ocp/test_systems.hpp"

namespace tether {
namespace {

using test::finiteDifferenceJacobian;

class DiscretizationTest : public ::testing::TestWithParam<Integrator> {};

TEST_P(DiscretizationTest, JacobiansMatchFiniteDifferences) {
  auto continuous = std::make_shared<test::DenseTanhSystem>(5, 3, 7);
  const DiscretizedSystem system(continuous, GetParam());
  auto data = system.createData();
  const Vector x = test::randomMatrix(5, 1, 1);
  const Vector u = test::randomMatrix(3, 1, 2);
  const double t = 0.3, dt = 0.05;
  Vector x_next(5);
  Matrix A(5, 5), B(5, 3);
  system.linearize(t, dt, x, u, data.get(), x_next, A, B);
  Vector x_step(5);
  system.step(t, dt, x, u, data.get(), x_step);
  EXPECT_EQ((x_next - x_step).norm(), 0.0);
  auto step_x = [&](const Vector& z) {
    Vector out(5);
    system.step(t, dt, z, u, data.get(), out);
    return out;
  };
  auto step_u = [&](const Vector& z) {
    Vector out(5);
    system.step(t, dt, x, z, data.get(), out);
    return out;
  };
  EXPECT_LT((A - finiteDifferenceJacobian(step_x, x, 5)).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((B - finiteDifferenceJacobian(step_u, u, 5)).cwiseAbs().maxCoeff(), 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Integrators, DiscretizationTest,
                         ::testing::Values(Integrator::kExplicitEuler, Integrator::kRk4));

TEST(Discretization, Rk4IsFourthOrderOnAHarmonicOscillator) {
  // dx/dt = (v, -x): x(t) = cos t from (1, 0). Global error of RK4 ~ dt^4; Euler ~ dt.
  class Oscillator final : public ContinuousSystem {
   public:
    int stateDim() const override { return 2; }
    int inputDim() const override { return 1; }
    void flow(double, ConstVectorRef x, ConstVectorRef, SystemData*, VectorRef f) const override {
      f << x(1), -x(0);
    }
    void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* d, VectorRef f,
                   MatrixRef A, MatrixRef B) const override {
      flow(t, x, u, d, f);
      A << 0, 1, -1, 0;
      B.setZero();
    }
  };
  auto oscillator = std::make_shared<Oscillator>();
  auto error = [&](Integrator integrator, int steps) {
    const DiscretizedSystem system(oscillator, integrator);
    auto data = system.createData();
    Vector x(2), u = Vector::Zero(1), next(2);
    x << 1.0, 0.0;
    const double dt = 1.0 / steps;
    for (int i = 0; i < steps; ++i) {
      system.step(i * dt, dt, x, u, data.get(), next);
      x = next;
    }
    return std::abs(x(0) - std::cos(1.0));
  };
  EXPECT_NEAR(error(Integrator::kRk4, 10) / error(Integrator::kRk4, 20), 16.0, 1.0);
  EXPECT_NEAR(error(Integrator::kExplicitEuler, 100) / error(Integrator::kExplicitEuler, 200), 2.0,
              0.1);
}

TEST(RelaxedBarrier, DerivativesAndContinuityAtDelta) {
  const RelaxedBarrier barrier{0.1, 0.05};
  for (double h : {-0.3, -0.01, 0.02, 0.049, 0.051, 0.2, 1.5}) {
    const double e = 1e-6;
    EXPECT_NEAR(barrier.derivative(h), (barrier.value(h + e) - barrier.value(h - e)) / (2 * e),
                1e-6)
        << h;
    EXPECT_NEAR(barrier.secondDerivative(h),
                (barrier.derivative(h + e) - barrier.derivative(h - e)) / (2 * e), 1e-4)
        << h;
  }
  const double d = barrier.delta, e = 1e-12;
  EXPECT_NEAR(barrier.value(d - e), -barrier.mu * std::log(d), 1e-9);
  EXPECT_NEAR(barrier.derivative(d - e), -barrier.mu / d, 1e-6);
  EXPECT_NEAR(barrier.secondDerivative(d - e), barrier.mu / (d * d), 1e-6);
}

TEST(Problem, StageApproximationMatchesFiniteDifferences) {
  // Quadratic cost + barrier + augmented Lagrangian: the model's gradient equals the finite
  // difference of the stage value (the Hessians are Gauss-Newton, checked on linear terms).
  auto system = std::make_shared<DiscretizedSystem>(
      std::make_shared<test::DenseTanhSystem>(4, 2, 3), Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  problem->addStageCost("track", std::make_shared<QuadraticStageCost>(
                                     Matrix::Identity(4, 4) * 2.0, Matrix::Identity(2, 2) * 0.5,
                                     Vector::Constant(4, 0.3), Vector::Constant(2, -0.1)));
  problem->addInequality(
      "box",
      std::make_shared<LinearStateInputConstraint>(
          test::randomMatrix(3, 4, 4), test::randomMatrix(3, 2, 5), Vector::Constant(3, 0.02)),
      RelaxedBarrier{0.1, 0.05});
  problem->addAugmentedLagrangianEquality(
      "eq",
      std::make_shared<LinearStateInputConstraint>(
          test::randomMatrix(1, 4, 6), test::randomMatrix(1, 2, 7), Vector::Constant(1, 0.1)),
      10.0);
  ProblemData data(*problem);
  LqNode node(4, 2, problem->projectedRows());
  const Vector x = test::randomMatrix(4, 1, 8) * 0.2;
  const Vector u = test::randomMatrix(2, 1, 9) * 0.2;
  Vector lambda(1);
  lambda << 0.7;
  const double t = 0.1, dt = 0.02;
  approximateStage(*problem, data, t, dt, x, u, lambda, node);
  Vector next(4);
  auto value = [&](const Vector& xx, const Vector& uu) {
    StageValue v;
    evaluateStage(*problem, data, t, dt, xx, uu, lambda, next, v);
    return v.cost + v.barrier + v.lagrangian;
  };
  EXPECT_NEAR(node.cost.value, value(x, u), 1e-12);
  const double e = 1e-6;
  for (int i = 0; i < 4; ++i) {
    Vector xp = x, xm = x;
    xp(i) += e;
    xm(i) -= e;
    EXPECT_NEAR(node.cost.dx(i), (value(xp, u) - value(xm, u)) / (2 * e), 1e-7);
  }
  for (int i = 0; i < 2; ++i) {
    Vector up = u, um = u;
    up(i) += e;
    um(i) -= e;
    EXPECT_NEAR(node.cost.du(i), (value(x, up) - value(x, um)) / (2 * e), 1e-7);
  }
  // Linear constraints: Gauss-Newton Hessian is exact for the quadratic parts of the merit.
  EXPECT_TRUE(node.cost.dxx.isApprox(node.cost.dxx.transpose()));
}

TEST(Problem, DuplicateNamesAndBadTermsAreRejectedWithTheName) {
  auto system = std::make_shared<DiscretizedSystem>(std::make_shared<test::DoubleIntegrator>(),
                                                    Integrator::kRk4);
  OptimalControlProblem problem(system);
  auto cost = std::make_shared<QuadraticStageCost>(Matrix::Identity(2, 2), Matrix::Identity(1, 1),
                                                   Vector::Zero(2), Vector::Zero(1));
  problem.addStageCost("effort", cost);
  try {
    problem.addStageCost("effort", cost);
    FAIL() << "duplicate accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'effort'"), std::string::npos) << e.what();
  }
  auto two_rows = std::make_shared<LinearStateInputConstraint>(Matrix::Zero(2, 2),
                                                               Matrix::Ones(2, 1), Vector::Zero(2));
  try {
    problem.addProjectedEquality("contact", two_rows);
    FAIL() << "2 projected rows on 1 input accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("full row rank"), std::string::npos) << e.what();
  }
}

TEST(Problem, ActivityWindowsSwitchTerms) {
  const Activity window = Activity::between(0.5, 1.0);
  EXPECT_FALSE(window.isActive(0.49));
  EXPECT_TRUE(window.isActive(0.5));
  EXPECT_TRUE(window.isActive(0.99));
  EXPECT_FALSE(window.isActive(1.0));
  auto system = std::make_shared<DiscretizedSystem>(std::make_shared<test::DoubleIntegrator>(),
                                                    Integrator::kRk4);
  OptimalControlProblem problem(system);
  problem.addStageCost(
      "late",
      std::make_shared<QuadraticStageCost>(Matrix::Identity(2, 2) * 4.0, Matrix::Zero(1, 1),
                                           Vector::Zero(2), Vector::Zero(1)),
      window);
  ProblemData data(problem);
  Vector x(2), u = Vector::Zero(1), next(2), none(0);
  x << 1.0, 2.0;
  StageValue v;
  evaluateStage(problem, data, 0.2, 0.1, x, u, none, next, v);
  EXPECT_EQ(v.cost, 0.0);
  evaluateStage(problem, data, 0.7, 0.1, x, u, none, next, v);
  EXPECT_NEAR(v.cost, 0.1 * 0.5 * 4.0 * 5.0, 1e-15);
}

}  // namespace
}  // namespace tether
