// Linear dynamics, quadratic cost: one solver iteration is the exact finite-horizon discrete LQR,
// checked against a Riccati recursion written here; over a long horizon the first gain is the
// steady-state DARE gain, computed independently by Hewer's (Newton-Kleinman) iteration.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "robot_server/ocp/ddp_solver.hpp"
#include "test/ocp/test_systems.hpp"

namespace tether {
namespace {

struct LqrCase {
  Matrix A, B, Q, R, Qf;
  Vector x0;
};

/// A random 4-state, 2-input system scaled to spectral radius 0.98 (so K = 0 is stabilizing).
LqrCase makeCase() {
  LqrCase c;
  c.A = test::randomMatrix(4, 4, 11);
  const double radius = c.A.eigenvalues().cwiseAbs().maxCoeff();
  c.A *= 0.98 / radius;
  c.B = test::randomMatrix(4, 2, 12);
  const Matrix L = test::randomMatrix(4, 4, 13);
  c.Q = L * L.transpose() + Matrix::Identity(4, 4);
  c.R = Matrix::Identity(2, 2) * 0.3;
  c.R(0, 1) = c.R(1, 0) = 0.05;
  c.Qf = c.Q * 2.0;
  c.x0 = test::randomMatrix(4, 1, 14) * 2.0;
  return c;
}

std::shared_ptr<OptimalControlProblem> makeProblem(const LqrCase& c) {
  auto problem = std::make_shared<OptimalControlProblem>(
      std::make_shared<test::LinearDiscreteSystem>(c.A, c.B));
  problem->addStageCost(
      "lqr", std::make_shared<QuadraticStageCost>(c.Q, c.R, Vector::Zero(4), Vector::Zero(2)));
  problem->addTerminalCost("final", std::make_shared<QuadraticTerminalCost>(c.Qf, Vector::Zero(4)));
  return problem;
}

TEST(Lqr, OneIterationIsTheFiniteHorizonLqr) {
  const LqrCase c = makeCase();
  SolverSettings settings;
  settings.num_nodes = 30;
  settings.horizon = 1.5;
  settings.max_iterations = 1;
  settings.num_threads = 2;
  DdpSolver solver(makeProblem(c), settings);
  const double dt = solver.timeStep();
  const int N = settings.num_nodes;
  const SolverResult& result = solver.solve(0.0, c.x0, Matrix::Zero(2, N));
  ASSERT_EQ(result.iterations, 1);
  ASSERT_TRUE(result.policy_valid) << result.message;

  // The test's own recursion: stage cost dt (x'Qx + u'Ru) / 2, terminal x'Qf x / 2.
  std::vector<Matrix> K(N);
  Matrix P = c.Qf;
  for (int n = N - 1; n >= 0; --n) {
    const Matrix S = c.R * dt + c.B.transpose() * P * c.B;
    K[n] = -S.ldlt().solve(c.B.transpose() * P * c.A);
    P = c.Q * dt + c.A.transpose() * P * c.A + c.A.transpose() * P * c.B * K[n];
    P = 0.5 * (P + P.transpose()).eval();
  }
  const double optimal_cost = 0.5 * c.x0.dot(P * c.x0);

  Vector x = c.x0;
  Vector x_open = c.x0;  // the u = 0 nominal the iteration started from
  for (int n = 0; n < N; ++n) {
    EXPECT_LT((solver.gain(n) - K[n]).cwiseAbs().maxCoeff(), 1e-9) << "node " << n;
    // From the u = 0 nominal: k_n = K_n x_bar_n.
    EXPECT_LT((solver.feedforward().col(n) - K[n] * x_open).cwiseAbs().maxCoeff(), 1e-9)
        << "node " << n;
    const Vector u = K[n] * x;
    EXPECT_LT((solver.inputs().col(n) - u).cwiseAbs().maxCoeff(), 1e-9) << "node " << n;
    EXPECT_LT((solver.states().col(n) - x).cwiseAbs().maxCoeff(), 1e-9) << "node " << n;
    x = c.A * x + c.B * u;
    x_open = c.A * x_open;
  }
  EXPECT_NEAR(result.cost, optimal_cost, 1e-9 * std::max(1.0, optimal_cost));
  EXPECT_NEAR(result.history.front().step, 1.0, 0.0);
}

TEST(Lqr, LongHorizonFirstGainIsTheDareGain) {
  const LqrCase c = makeCase();
  SolverSettings settings;
  settings.num_nodes = 300;
  settings.horizon = 300 * 0.05;
  settings.max_iterations = 1;
  DdpSolver solver(makeProblem(c), settings);
  const double dt = solver.timeStep();
  solver.solve(0.0, c.x0, Matrix::Zero(2, settings.num_nodes));
  ASSERT_TRUE(solver.result().policy_valid);

  // Hewer: solve the closed-loop Lyapunov equation for P_i, then K_{i+1} = -(R + B'PB)^-1 B'PA.
  const Matrix Q = c.Q * dt, R = c.R * dt;
  Matrix K = Matrix::Zero(2, 4);
  Matrix P;
  for (int i = 0; i < 60; ++i) {
    const Matrix Acl = c.A + c.B * K;
    const Matrix M = Q + K.transpose() * R * K;
    // vec(P) = (I - Acl' (x) Acl')^-1 vec(M)
    Matrix kron(16, 16);
    for (int r = 0; r < 4; ++r) {
      for (int s = 0; s < 4; ++s) kron.block(4 * r, 4 * s, 4, 4) = Acl(s, r) * Acl.transpose();
    }
    const Vector vecP =
        (Matrix::Identity(16, 16) - kron).fullPivLu().solve(Eigen::Map<const Vector>(M.data(), 16));
    P = Eigen::Map<const Matrix>(vecP.data(), 4, 4);
    K = -(R + c.B.transpose() * P * c.B).ldlt().solve(c.B.transpose() * P * c.A);
  }
  const Matrix residual = c.A.transpose() * P * c.A - P + Q -
                          c.A.transpose() * P * c.B * (R + c.B.transpose() * P * c.B).inverse() *
                              c.B.transpose() * P * c.A;
  ASSERT_LT(residual.cwiseAbs().maxCoeff(), 1e-10) << "the test's DARE solution is wrong";
  EXPECT_LT((solver.gain(0) - K).cwiseAbs().maxCoeff(), 1e-9);
  // A mid-horizon gain too; the last gains are still far from steady state (terminal weight).
  EXPECT_LT((solver.gain(100) - K).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT((solver.gain(settings.num_nodes - 1) - K).cwiseAbs().maxCoeff(), 1e-3);
}

}  // namespace
}  // namespace tether
