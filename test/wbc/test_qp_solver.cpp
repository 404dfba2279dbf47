// DenseQpSolver against closed forms (unconstrained, equality-only KKT system, a 2-D problem with a
// known active set), the KKT conditions on random problems, an independent brute-force enumeration
// of active sets, infeasible, degenerate and invalid problems, and the heap (nothing allocated in
// solve(); test/util/allocation_counter).

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "robot_server/wbc/qp_solver.hpp"
#include "test/util/allocation_counter.hpp"

namespace tether {
namespace {

struct Qp {
  Eigen::MatrixXd H, A, C;
  Eigen::VectorXd g, b, d;
  int n() const { return static_cast<int>(H.rows()); }
};

Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
  return m;
}

Eigen::MatrixXd randomSpd(int n, std::mt19937& rng) {
  const Eigen::MatrixXd m = randomMatrix(n, n, rng);
  return m * m.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
}

/// Feasible by construction: constraints hold at a random point, a third of the inequalities
/// with equality; the gradient pushes the unconstrained minimum far outside.
Qp randomFeasibleQp(int n, int me, int mi, std::mt19937& rng) {
  Qp qp;
  qp.H = randomSpd(n, rng);
  qp.g = 5.0 * randomMatrix(n, 1, rng);
  const Eigen::VectorXd z_feasible = randomMatrix(n, 1, rng);
  qp.A = randomMatrix(me, n, rng);
  qp.b = qp.A * z_feasible;
  qp.C = randomMatrix(mi, n, rng);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  qp.d = qp.C * z_feasible;
  for (int i = 0; i < mi; ++i) {
    if (i % 3 != 0) qp.d(i) -= uniform(rng);
  }
  return qp;
}

QpStatus solve(DenseQpSolver& solver, const Qp& qp, Eigen::VectorXd& z) {
  z.setZero(qp.n());
  return solver.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d, z);
}

/// Stationarity, primal and dual feasibility and complementarity at (z, multipliers).
void expectKkt(const Qp& qp, const Eigen::VectorXd& z, const Eigen::VectorXd& lambda,
               double tolerance) {
  const int me = static_cast<int>(qp.A.rows()), mi = static_cast<int>(qp.C.rows());
  ASSERT_EQ(lambda.size(), me + mi);
  const Eigen::VectorXd lambda_eq = lambda.head(me), lambda_in = lambda.tail(mi);
  const Eigen::VectorXd stationarity =
      qp.H * z + qp.g - qp.A.transpose() * lambda_eq - qp.C.transpose() * lambda_in;
  const double scale = 1.0 + qp.g.lpNorm<Eigen::Infinity>();
  EXPECT_LT(stationarity.lpNorm<Eigen::Infinity>(), tolerance * scale);
  if (me > 0) {
    EXPECT_LT((qp.A * z - qp.b).lpNorm<Eigen::Infinity>(), tolerance);
  }
  if (mi > 0) {
    const Eigen::VectorXd slack = qp.C * z - qp.d;
    EXPECT_GT(slack.minCoeff(), -tolerance);
    EXPECT_GE(lambda_in.minCoeff(), 0.0);
    EXPECT_LT(slack.cwiseProduct(lambda_in).cwiseAbs().maxCoeff(), tolerance * scale);
  }
}

/// Independent reference: every subset S of the inequalities (with all equalities) gives the KKT
/// linear system of min 0.5 z'Hz + g'z s.t. A z = b, C_S z = d_S; the optimum is the one that is
/// primal feasible with non-negative multipliers (unique for H positive definite).
bool bruteForce(const Qp& qp, Eigen::VectorXd& z_best, double& objective_best) {
  const int n = qp.n(), me = static_cast<int>(qp.A.rows()), mi = static_cast<int>(qp.C.rows());
  bool found = false;
  objective_best = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1u << mi); ++mask) {
    std::vector<int> set;
    for (int i = 0; i < mi; ++i)
      if (mask & (1u << i)) set.push_back(i);
    const int m = me + static_cast<int>(set.size());
    if (m > n) continue;
    Eigen::MatrixXd N(m, n);
    Eigen::VectorXd rhs(m);
    N.topRows(me) = qp.A;
    rhs.head(me) = qp.b;
    for (std::size_t k = 0; k < set.size(); ++k) {
      N.row(me + static_cast<int>(k)) = qp.C.row(set[k]);
      rhs(me + static_cast<int>(k)) = qp.d(set[k]);
    }
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
    K.topLeftCorner(n, n) = qp.H;
    K.topRightCorner(n, m) = -N.transpose();
    K.bottomLeftCorner(m, n) = N;
    Eigen::VectorXd k_rhs(n + m);
    k_rhs << -qp.g, rhs;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd solution = lu.solve(k_rhs);
    const Eigen::VectorXd z = solution.head(n), lambda = solution.tail(m);
    if (mi > 0 && (qp.C * z - qp.d).minCoeff() < -1e-9) continue;
    if (m > me && lambda.tail(m - me).minCoeff() < -1e-9) continue;
    const double objective = 0.5 * z.dot(qp.H * z) + qp.g.dot(z);
    if (found) {
      // Any other KKT point must be the same point (a degenerate active set).
      EXPECT_LT((z - z_best).lpNorm<Eigen::Infinity>(), 1e-7);
    } else {
      z_best = z;
      objective_best = objective;
    }
    found = true;
  }
  return found;
}

TEST(DenseQpSolver, UnconstrainedIsMinusHInverseG) {
  std::mt19937 rng(1);
  const int n = 12;
  Qp qp;
  qp.H = randomSpd(n, rng);
  qp.g = randomMatrix(n, 1, rng);
  qp.A.resize(0, n);
  qp.b.resize(0);
  qp.C.resize(0, n);
  qp.d.resize(0);
  DenseQpSolver solver(n, 0, 0);
  Eigen::VectorXd z;
  ASSERT_EQ(solve(solver, qp, z), QpStatus::kSolved) << solver.lastError();
  const Eigen::VectorXd expected = -qp.H.ldlt().solve(qp.g);
  EXPECT_LT((z - expected).lpNorm<Eigen::Infinity>(), 1e-10);
  EXPECT_NEAR(solver.objective(), -0.5 * qp.g.dot(qp.H.ldlt().solve(qp.g)), 1e-10);
  EXPECT_EQ(solver.numActive(), 0);
  EXPECT_EQ(solver.iterations(), 0);
}

TEST(DenseQpSolver, EqualityOnlyEqualsTheKktSystemSolution) {
  std::mt19937 rng(2);
  const int n = 20, me = 8;
  Qp qp = randomFeasibleQp(n, me, 0, rng);
  DenseQpSolver solver(n, me, 0);
  Eigen::VectorXd z;
  ASSERT_EQ(solve(solver, qp, z), QpStatus::kSolved) << solver.lastError();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + me, n + me);
  K.topLeftCorner(n, n) = qp.H;
  K.topRightCorner(n, me) = -qp.A.transpose();
  K.bottomLeftCorner(me, n) = qp.A;
  Eigen::VectorXd rhs(n + me);
  rhs << -qp.g, qp.b;
  const Eigen::VectorXd expected = K.fullPivLu().solve(rhs);
  EXPECT_LT((z - expected.head(n)).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT((solver.multipliers() - expected.tail(me)).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_EQ(solver.numActive(), me);
}

// min z1^2 + 0.5 z2^2 - 4 z1 - 4 z2  s.t.  z2 <= 2.5, z1 + z2 <= 4, z1 >= 0. The unconstrained
// minimum (2, 4) violates both upper constraints; on z1 + z2 = 4 alone the minimum (4/3, 8/3)
// still violates z2 <= 2.5; with both active z = (1.5, 2.5), Hz + g = (-1, -1.5) =
// 0.5 (0, -1) + 1 (-1, -1): multipliers (0.5, 1, 0), objective -10.625.
TEST(DenseQpSolver, TwoDimensionalProblemWithKnownActiveSet) {
  Qp qp;
  qp.H = Eigen::Vector2d(2.0, 1.0).asDiagonal();
  qp.g = Eigen::Vector2d(-4.0, -4.0);
  qp.A.resize(0, 2);
  qp.b.resize(0);
  qp.C.resize(3, 2);
  qp.C << 0.0, -1.0, -1.0, -1.0, 1.0, 0.0;
  qp.d = Eigen::Vector3d(-2.5, -4.0, 0.0);
  DenseQpSolver solver(2, 0, 3);
  Eigen::VectorXd z;
  ASSERT_EQ(solve(solver, qp, z), QpStatus::kSolved) << solver.lastError();
  EXPECT_NEAR(z(0), 1.5, 1e-12);
  EXPECT_NEAR(z(1), 2.5, 1e-12);
  EXPECT_NEAR(solver.multipliers()(0), 0.5, 1e-12);
  EXPECT_NEAR(solver.multipliers()(1), 1.0, 1e-12);
  EXPECT_EQ(solver.multipliers()(2), 0.0);
  EXPECT_NEAR(solver.objective(), -10.625, 1e-12);
  ASSERT_EQ(solver.numActive(), 2);
  EXPECT_GE(solver.iterations(), 2);
}

TEST(DenseQpSolver, RandomProblemsSatisfyKkt) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> size(10, 36);
  DenseQpSolver solver(36, 18, 72);
  int total_active = 0, total_drops = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = size(rng);
    const int me = std::uniform_int_distribution<int>(0, n / 2)(rng);
    const int mi = std::uniform_int_distribution<int>(0, 2 * n)(rng);
    const Qp qp = randomFeasibleQp(n, me, mi, rng);
    Eigen::VectorXd z;
    ASSERT_EQ(solve(solver, qp, z), QpStatus::kSolved)
        << "trial " << trial << ": " << solver.lastError();
    expectKkt(qp, z, solver.multipliers(), 1e-8);
    EXPECT_NEAR(solver.objective(), 0.5 * z.dot(qp.H * z) + qp.g.dot(z), 1e-9);
    const int active_inequalities = solver.numActive() - me;
    total_active += active_inequalities;
    total_drops += (solver.iterations() - active_inequalities) / 2;  // changes = adds + drops
  }
  // The inequalities are exercised, and so is dropping a constraint from the active set.
  EXPECT_GT(total_active, 200);
  EXPECT_GT(total_drops, 20);
}

TEST(DenseQpSolver, MatchesBruteForceActiveSetEnumeration) {
  std::mt19937 rng(4);
  DenseQpSolver solver(6, 2, 8);
  int with_active = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = std::uniform_int_distribution<int>(2, 6)(rng);
    const int me = std::uniform_int_distribution<int>(0, std::min(2, n - 1))(rng);
    const int mi = std::uniform_int_distribution<int>(1, 8)(rng);
    const Qp qp = randomFeasibleQp(n, me, mi, rng);
    Eigen::VectorXd z_reference;
    double objective_reference = 0.0;
    ASSERT_TRUE(bruteForce(qp, z_reference, objective_reference)) << "trial " << trial;
    Eigen::VectorXd z;
    ASSERT_EQ(solve(solver, qp, z), QpStatus::kSolved)
        << "trial " << trial << ": " << solver.lastError();
    EXPECT_LT((z - z_reference).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
    EXPECT_NEAR(solver.objective(), objective_reference, 1e-8);
    with_active += solver.numActive() > me ? 1 : 0;
  }
  EXPECT_GT(with_active, 200);  // most references are not the unconstrained minimum
}

TEST(DenseQpSolver, InfeasibleProblemsAreReportedAndZIsUntouched) {
  std::mt19937 rng(5);
  const int n = 8;
  Qp qp = randomFeasibleQp(n, 2, 10, rng);
  // c'z >= 1 and -c'z >= 0 contradict each other.
  qp.C.conservativeResize(12, n);
  qp.d.conservativeResize(12);
  qp.C.row(10) = randomMatrix(1, n, rng);
  qp.C.row(11) = -qp.C.row(10);
  qp.d(10) = 1.0;
  qp.d(11) = 0.0;
  DenseQpSolver solver(n, 4, 12);
  Eigen::VectorXd z = Eigen::VectorXd::Constant(n, 7.0);
  EXPECT_EQ(solver.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d, z), QpStatus::kInfeasible);
  EXPECT_EQ(z, Eigen::VectorXd::Constant(n, 7.0));
  EXPECT_FALSE(solver.lastError().empty());
  EXPECT_TRUE(std::isnan(solver.objective()));
  EXPECT_EQ(solver.multipliers(), Eigen::VectorXd::Zero(14));

  // Inconsistent equalities: the same row with two right-hand sides.
  Qp eq = randomFeasibleQp(n, 3, 0, rng);
  eq.A.conservativeResize(4, n);
  eq.b.conservativeResize(4);
  eq.A.row(3) = eq.A.row(1);
  eq.b(3) = eq.b(1) + 0.5;
  EXPECT_EQ(solver.solve(eq.H, eq.g, eq.A, eq.b, eq.C, eq.d, z), QpStatus::kInfeasible);
  EXPECT_EQ(z, Eigen::VectorXd::Constant(n, 7.0));

  // Equalities that leave no room for an inequality: z1 = 0 and z1 >= 1.
  Qp box;
  box.H = Eigen::MatrixXd::Identity(2, 2);
  box.g = Eigen::Vector2d(1.0, -1.0);
  box.A = Eigen::RowVector2d(1.0, 0.0);
  box.b = Eigen::VectorXd::Zero(1);
  box.C = Eigen::RowVector2d(1.0, 0.0);
  box.d = Eigen::VectorXd::Ones(1);
  Eigen::VectorXd z2 = Eigen::VectorXd::Zero(2);
  EXPECT_EQ(solver.solve(box.H, box.g, box.A, box.b, box.C, box.d, z2), QpStatus::kInfeasible);
}

TEST(DenseQpSolver, DuplicatedConstraintsGiveTheSameSolution) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 16, me = 4, mi = 24;
    const Qp qp = randomFeasibleQp(n, me, mi, rng);
    DenseQpSolver solver(n, 2 * me, 2 * mi + 1);
    Eigen::VectorXd z;
    ASSERT_EQ(solve(solver, qp, z), QpStatus::kSolved) << solver.lastError();
    ASSERT_GT(solver.numActive(), me);
    const Eigen::VectorXd lambda = solver.multipliers();
    // Every row twice: the first inequality as a scaled copy, and a zero row 0 >= -1 between.
    Qp doubled;
    doubled.H = qp.H;
    doubled.g = qp.g;
    doubled.A.resize(2 * me, n);
    doubled.A << qp.A, qp.A;
    doubled.b.resize(2 * me);
    doubled.b << qp.b, qp.b;
    doubled.C.resize(2 * mi + 1, n);
    doubled.C << qp.C, 3.0 * qp.C.row(0), Eigen::RowVectorXd::Zero(n), qp.C.bottomRows(mi - 1);
    doubled.d.resize(2 * mi + 1);
    doubled.d << qp.d, 3.0 * qp.d(0), -1.0, qp.d.tail(mi - 1);
    Eigen::VectorXd z_doubled;
    ASSERT_EQ(solve(solver, doubled, z_doubled), QpStatus::kSolved) << solver.lastError();
    EXPECT_LT((z_doubled - z).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    expectKkt(doubled, z_doubled, solver.multipliers(), 1e-8);
    // Each original multiplier is shared among its copies.
    const Eigen::VectorXd mu = solver.multipliers();
    for (int i = 0; i < me; ++i) EXPECT_NEAR(mu(i) + mu(me + i), lambda(i), 1e-7);
    const Eigen::VectorXd mu_in = mu.tail(2 * mi + 1);
    EXPECT_NEAR(mu_in(0) + 3.0 * mu_in(mi), lambda(me), 1e-7);
    EXPECT_EQ(mu_in(mi + 1), 0.0);
    for (int i = 1; i < mi; ++i) EXPECT_NEAR(mu_in(i) + mu_in(mi + 1 + i), lambda(me + i), 1e-7);
  }
}

TEST(DenseQpSolver, InvalidInputIsRejectedWithAReasonAndZIsUntouched) {
  std::mt19937 rng(7);
  const int n = 6;
  Qp qp = randomFeasibleQp(n, 2, 4, rng);
  DenseQpSolver solver(n, 2, 4);
  const Eigen::VectorXd untouched = Eigen::VectorXd::Constant(n, -3.0);
  Eigen::VectorXd z = untouched;
  auto expectInvalid = [&](const Qp& bad, const char* needle) {
    z = untouched;
    EXPECT_EQ(solver.solve(bad.H, bad.g, bad.A, bad.b, bad.C, bad.d, z), QpStatus::kInvalidInput);
    EXPECT_EQ(z, untouched);
    EXPECT_NE(solver.lastError().find(needle), std::string::npos) << solver.lastError();
  };
  Qp nan_g = qp;
  nan_g.g(2) = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(nan_g, "non-finite");
  Qp inf_c = qp;
  inf_c.C(1, 3) = std::numeric_limits<double>::infinity();
  expectInvalid(inf_c, "non-finite");
  Qp nan_b = qp;
  nan_b.b(0) = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(nan_b, "non-finite");
  Qp too_many = randomFeasibleQp(n, 2, 5, rng);
  expectInvalid(too_many, "exceed the capacities");
  Qp too_big = randomFeasibleQp(n + 1, 1, 1, rng);
  z.resize(n + 1);
  EXPECT_EQ(solve(solver, too_big, z), QpStatus::kInvalidInput);
  z.resize(n);
  Qp indefinite = qp;
  indefinite.H(0, 0) = -1.0;
  expectInvalid(indefinite, "positive definite");
  Qp wrong_b = qp;
  wrong_b.b.resize(1);
  expectInvalid(wrong_b, "A must be");
  // Overflow inside the solver: a non-finite iterate is never reported as solved.
  Qp overflow = qp;
  overflow.H = 1e-300 * Eigen::MatrixXd::Identity(n, n);
  overflow.g.setConstant(1e300);
  z = untouched;
  EXPECT_EQ(solver.solve(overflow.H, overflow.g, overflow.A, overflow.b, overflow.C, overflow.d, z),
            QpStatus::kNumericalFailure)
      << solver.lastError();
  EXPECT_EQ(z, untouched);
  // After the failures a valid problem still solves.
  z = untouched;
  EXPECT_EQ(solver.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d, z), QpStatus::kSolved);
  EXPECT_TRUE(solver.lastError().empty());
  EXPECT_TRUE(z.allFinite());
  EXPECT_THROW(DenseQpSolver(0, 1, 1), std::invalid_argument);
  EXPECT_THROW(DenseQpSolver(2, 1, 1, QpSettings{0, 1e-9}), std::invalid_argument);
}

TEST(DenseQpSolver, MaxIterationsIsReported) {
  std::mt19937 rng(8);
  Qp qp = randomFeasibleQp(20, 0, 40, rng);
  DenseQpSolver unlimited(20, 0, 40);
  Eigen::VectorXd z;
  ASSERT_EQ(solve(unlimited, qp, z), QpStatus::kSolved);
  ASSERT_GT(unlimited.iterations(), 2);
  DenseQpSolver limited(20, 0, 40, QpSettings{unlimited.iterations() - 1, 1e-9});
  EXPECT_EQ(solve(limited, qp, z), QpStatus::kMaxIterations);
  DenseQpSolver enough(20, 0, 40, QpSettings{unlimited.iterations(), 1e-9});
  EXPECT_EQ(solve(enough, qp, z), QpStatus::kSolved);
}

TEST(DenseQpSolver, SolveAllocatesNothingWithinCapacity) {
  std::mt19937 rng(9);
  // WBC-sized (36 variables, 18 equalities, 56 inequalities) and smaller (feet in swing).
  std::vector<Qp> problems = {randomFeasibleQp(36, 18, 56, rng), randomFeasibleQp(30, 12, 40, rng),
                              randomFeasibleQp(18, 0, 36, rng), randomFeasibleQp(36, 18, 56, rng)};
  DenseQpSolver solver(36, 18, 56);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(36);
  std::vector<Eigen::VectorXd> solutions(problems.size(), Eigen::VectorXd::Zero(36));
  Qp bad = problems[0];
  bad.g(0) = std::numeric_limits<double>::quiet_NaN();
  int active = 0;
  const std::size_t before = test::allocationCount();
  // The failure path does not allocate either.
  EXPECT_EQ(solver.solve(bad.H, bad.g, bad.A, bad.b, bad.C, bad.d, z), QpStatus::kInvalidInput);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Qp& qp = problems[k];
    auto zk = solutions[k].head(qp.n());
    EXPECT_EQ(solver.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d, zk), QpStatus::kSolved);
    active += solver.numActive();
  }
  const std::size_t after = test::allocationCount();
  EXPECT_EQ(after - before, 0u);
  EXPECT_GT(active, 48);  // the active-set changes ran
  { const Eigen::VectorXd other = Eigen::VectorXd::Zero(100); }
  EXPECT_GT(test::allocationCount(), after);  // the counter does count
  expectKkt(problems.back(), solutions.back(), solver.multipliers(), 1e-8);
}

}  // namespace
}  // namespace tether
