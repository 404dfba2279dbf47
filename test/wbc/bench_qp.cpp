// bench_qp: the whole-body controller's QP (legged manipulator: 24 accelerations + 12 contact
// forces, 6 floating-base rows of the equations of motion + 12 stance-foot rows, 4 friction
// pyramids with a minimum normal force + 18 two-sided torque limits = 56 inequalities), seeded,
// solved many times by DenseQpSolver and by ALGLIB's minqp in the same run; both must reach the
// same solution. --json prints {"wbc_qp": {...}} on stdout and nothing else; --quick times a tenth
// of the solves and only ALGLIB's dense IPM, the one the JSON reports (for the suite).
//   bench_qp [--quick] [--json]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <optimization.h>
#include <Eigen/Dense>

#include "common/rotations.hpp"
#include "robot_server/wbc/qp_solver.hpp"

namespace {

using namespace tether;

constexpr int kNv = 24, kFeet = 4, kNf = 3 * kFeet, kN = kNv + kNf;
constexpr int kEqualities = 6 + kNf, kInequalities = 5 * kFeet + 2 * (kNv - 6);

struct WbcQp {
  Eigen::MatrixXd H, A, C;
  Eigen::VectorXd g, b, d;
};

/// A stance tick of the legged manipulator's weighted WBC with a random (seeded) state: mass
/// matrix of a 50 kg body, foot Jacobians on the base and each leg's joints, PD task
/// accelerations that push a few torques and one foot's friction onto their limits.
WbcQp makeWbcQp(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int rows, int cols, double scale) {
    Eigen::MatrixXd m(rows, cols);
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) m(i, j) = scale * normal(rng);
    return m;
  };
  // Mass matrix: base (50 kg, inertia ~ 1-3 kg m^2), joints 0.02 - 0.5 kg m^2, coupled.
  Eigen::VectorXd inertia(kNv);
  inertia << 50, 50, 50, 1.2, 2.8, 3.0, Eigen::VectorXd::Constant(12, 0.3),
      Eigen::VectorXd::Constant(6, 0.05);
  const Eigen::MatrixXd coupling = random(kNv, kNv, 0.05);
  Eigen::MatrixXd M = inertia.cwiseSqrt().asDiagonal() *
                      (Eigen::MatrixXd::Identity(kNv, kNv) + coupling * coupling.transpose()) *
                      inertia.cwiseSqrt().asDiagonal();
  M = 0.5 * (M + M.transpose()).eval();
  Eigen::VectorXd h = random(kNv, 1, 2.0);
  h(2) += 50.0 * 9.81;  // gravity on the base
  // Foot contact Jacobians (3 x 24 each): base translation and rotation, the foot's own leg.
  Eigen::MatrixXd Jc = Eigen::MatrixXd::Zero(kNf, kNv);
  const double hip_x[kFeet] = {0.3, 0.3, -0.3, -0.3}, hip_y[kFeet] = {0.15, -0.15, 0.15, -0.15};
  for (int k = 0; k < kFeet; ++k) {
    const Eigen::Vector3d foot(hip_x[k] + 0.02 * normal(rng), hip_y[k] + 0.02 * normal(rng),
                               -0.45 + 0.02 * normal(rng));
    Jc.block<3, 3>(3 * k, 0).setIdentity();
    Jc.block<3, 3>(3 * k, 3) = -skew(foot);
    Jc.block<3, 3>(3 * k, 6 + 3 * k) = random(3, 3, 0.25);
  }
  const Eigen::VectorXd jdot_v = random(kNf, 1, 0.5);
  const Eigen::MatrixXd Jee = random(6, kNv, 0.4);

  WbcQp qp;
  // Tasks: base and joint PD accelerations, end-effector acceleration, contact forces near
  // the static split, small regularization.
  Eigen::VectorXd a_base = random(6, 1, 2.0), a_joint = random(kNv - 6, 1, 15.0);
  a_base(1) += 4.0;  // a lateral push: friction works
  const Eigen::VectorXd a_ee = random(6, 1, 3.0);
  Eigen::VectorXd f_ref = Eigen::VectorXd::Zero(kNf);
  for (int k = 0; k < kFeet; ++k) f_ref(3 * k + 2) = 50.0 * 9.81 / kFeet;
  const double w_base = 100.0, w_joint = 1.0, w_ee = 10.0, w_force = 1e-2, eps = 1e-6;
  qp.H = eps * Eigen::MatrixXd::Identity(kN, kN);
  qp.g = Eigen::VectorXd::Zero(kN);
  qp.H.topLeftCorner(6, 6).diagonal().array() += w_base;
  qp.g.head(6) -= w_base * a_base;
  qp.H.block(6, 6, kNv - 6, kNv - 6).diagonal().array() += w_joint;
  qp.g.segment(6, kNv - 6) -= w_joint * a_joint;
  qp.H.topLeftCorner(kNv, kNv) += w_ee * Jee.transpose() * Jee;
  qp.g.head(kNv) -= w_ee * Jee.transpose() * a_ee;
  qp.H.bottomRightCorner(kNf, kNf).diagonal().array() += w_force;
  qp.g.tail(kNf) -= w_force * f_ref;

  // Equalities: M_b qdd - J_c,b' f = -h_b; J_c qdd = -Jdot v.
  qp.A = Eigen::MatrixXd::Zero(kEqualities, kN);
  qp.b.resize(kEqualities);
  qp.A.topLeftCorner(6, kNv) = M.topRows(6);
  qp.A.topRightCorner(6, kNf) = -Jc.leftCols(6).transpose();
  qp.b.head(6) = -h.head(6);
  qp.A.bottomLeftCorner(kNf, kNv) = Jc;
  qp.b.tail(kNf) = -jdot_v;

  // Inequalities: mu f_z -+ f_x >= 0, mu f_z -+ f_y >= 0, f_z >= f_min;
  // -tau_max <= M_j qdd + h_j - J_c,j' f <= tau_max.
  qp.C = Eigen::MatrixXd::Zero(kInequalities, kN);
  qp.d = Eigen::VectorXd::Zero(kInequalities);
  const double mu = 0.7 / std::sqrt(2.0), f_min = 2.0;
  for (int k = 0; k < kFeet; ++k) {
    const int row = 5 * k, col = kNv + 3 * k;
    for (int axis = 0; axis < 2; ++axis) {
      for (int sign = 0; sign < 2; ++sign) {
        qp.C(row + 2 * axis + sign, col + 2) = mu;
        qp.C(row + 2 * axis + sign, col + axis) = sign == 0 ? -1.0 : 1.0;
      }
    }
    qp.C(row + 4, col + 2) = 1.0;
    qp.d(row + 4) = f_min;
  }
  Eigen::VectorXd tau_max(kNv - 6);
  tau_max << Eigen::VectorXd::Constant(12, 30.0), Eigen::VectorXd::Constant(6, 6.0);
  const int torque_row = 5 * kFeet, nj = kNv - 6;
  Eigen::MatrixXd torque(nj, kN);  // tau = torque z + h_j
  torque << M.bottomRows(nj), -Jc.rightCols(nj).transpose();
  qp.C.middleRows(torque_row, nj) = -torque;
  qp.d.segment(torque_row, nj) = h.tail(nj) - tau_max;
  qp.C.middleRows(torque_row + nj, nj) = torque;
  qp.d.segment(torque_row + nj, nj) = -tau_max - h.tail(nj);
  return qp;
}

/// ALGLIB minqp with the problem copied into its arrays on every solve (as a WBC tick would).
class AlglibQp {
 public:
  enum class Algorithm { kDenseIpm, kDenseAul, kBleic };

  explicit AlglibQp(Algorithm algorithm) {
    alglib::minqpcreate(kN, state_);
    switch (algorithm) {
      case Algorithm::kDenseIpm:
        alglib::minqpsetalgodenseipm(state_, 1e-10);
        break;
      case Algorithm::kDenseAul:
        alglib::minqpsetalgodenseaul(state_, 1e-12, 1e4, 15);
        break;
      case Algorithm::kBleic:
        alglib::minqpsetalgobleic(state_, 0.0, 0.0, 1e-12, 0);
        break;
    }
    H_.setlength(kN, kN);
    g_.setlength(kN);
    c_.setlength(kEqualities + kInequalities, kN + 1);
    ct_.setlength(kEqualities + kInequalities);
    x_.setlength(kN);
  }

  /// false when ALGLIB reports a failure.
  bool solve(const WbcQp& qp, Eigen::VectorXd& z) {
    for (int i = 0; i < kN; ++i) {
      g_[i] = qp.g(i);
      for (int j = 0; j < kN; ++j) H_[i][j] = qp.H(i, j);
    }
    for (int i = 0; i < kEqualities; ++i) {
      for (int j = 0; j < kN; ++j) c_[i][j] = qp.A(i, j);
      c_[i][kN] = qp.b(i);
      ct_[i] = 0;
    }
    for (int i = 0; i < kInequalities; ++i) {
      for (int j = 0; j < kN; ++j) c_[kEqualities + i][j] = qp.C(i, j);
      c_[kEqualities + i][kN] = qp.d(i);
      ct_[kEqualities + i] = 1;
    }
    alglib::minqpsetquadraticterm(state_, H_, false);
    alglib::minqpsetlinearterm(state_, g_);
    alglib::minqpsetlc(state_, c_, ct_);
    alglib::minqpsetscaleautodiag(state_);
    alglib::minqpoptimize(state_);
    alglib::minqpresultsbuf(state_, x_, report_);
    for (int i = 0; i < kN; ++i) z(i) = x_[i];
    return report_.terminationtype > 0;
  }
  int outerIterations() const { return static_cast<int>(report_.outeriterationscount); }
  int innerIterations() const { return static_cast<int>(report_.inneriterationscount); }

 private:
  alglib::minqpstate state_;
  alglib::minqpreport report_;
  alglib::real_2d_array H_, c_;
  alglib::real_1d_array g_, x_;
  alglib::integer_1d_array ct_;
};

struct Timing {
  double median_us = 0.0, p99_us = 0.0;
};

Timing percentiles(std::vector<double> us) {
  std::sort(us.begin(), us.end());
  return Timing{us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)]};
}

/// Times `solve(problem index)` once per call, cycling through the problems.
template <typename Solve>
Timing measure(int calls, int problems, Solve&& solve) {
  for (int i = 0; i < std::min(calls, 50); ++i) solve(i % problems);  // warm-up
  std::vector<double> us(static_cast<std::size_t>(calls));
  for (int i = 0; i < calls; ++i) {
    const auto start = std::chrono::steady_clock::now();
    solve(i % problems);
    const auto stop = std::chrono::steady_clock::now();
    us[static_cast<std::size_t>(i)] =
        std::chrono::duration<double, std::micro>(stop - start).count();
  }
  return percentiles(std::move(us));
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int own_calls = 20000, alglib_calls = 1000;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
      own_calls = 2000;
      alglib_calls = 100;
    } else {
      std::fprintf(stderr, "bench_qp: unknown argument '%s' (usage: bench_qp [--quick] [--json])\n",
                   argv[i]);
      return 2;
    }
  }
  constexpr int kProblems = 32;
  std::mt19937 rng(11);
  std::vector<WbcQp> problems;
  for (int i = 0; i < kProblems; ++i) problems.push_back(makeWbcQp(rng));

  // Own solver: every problem solved once for the reference solutions and counts.
  DenseQpSolver solver(kN, kEqualities, kInequalities);
  std::vector<Eigen::VectorXd> own(kProblems, Eigen::VectorXd::Zero(kN));
  std::vector<int> iterations, active;
  int active_friction = 0, active_torque = 0;
  for (int i = 0; i < kProblems; ++i) {
    const WbcQp& qp = problems[i];
    const QpStatus status = solver.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d, own[i]);
    if (status != QpStatus::kSolved) {
      std::fprintf(stderr, "bench_qp: problem %d: %s: %s\n", i, qpStatusName(status),
                   solver.lastError().c_str());
      return 1;
    }
    iterations.push_back(solver.iterations());
    active.push_back(solver.numActive() - kEqualities);
    for (const int id : solver.activeSet()) {
      if (id >= kEqualities + 5 * kFeet) {
        ++active_torque;
      } else if (id >= kEqualities) {
        ++active_friction;
      }
    }
  }
  Eigen::VectorXd z = Eigen::VectorXd::Zero(kN);
  const Timing own_timing = measure(own_calls, kProblems, [&](int i) {
    const WbcQp& qp = problems[i];
    solver.solve(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d, z);
    benchmark::DoNotOptimize(z.data());
  });

  struct AlglibCase {
    const char* name;
    AlglibQp::Algorithm algorithm;
    Timing timing;
    double max_difference = 0.0;
    int failures = 0, outer_iterations = 0, inner_iterations = 0;
  };
  std::vector<AlglibCase> cases = {{"dense_ipm", AlglibQp::Algorithm::kDenseIpm, {}},
                                   {"dense_aul", AlglibQp::Algorithm::kDenseAul, {}},
                                   {"bleic", AlglibQp::Algorithm::kBleic, {}}};
  if (quick)
    cases.erase(cases.begin() + 1, cases.end());  // the JSON's dense IPM: BLEIC takes seconds
  for (AlglibCase& c : cases) {
    AlglibQp alglib_qp(c.algorithm);
    for (int i = 0; i < kProblems; ++i) {
      if (!alglib_qp.solve(problems[i], z)) ++c.failures;
      c.outer_iterations = std::max(c.outer_iterations, alglib_qp.outerIterations());
      c.inner_iterations = std::max(c.inner_iterations, alglib_qp.innerIterations());
      c.max_difference = std::max(c.max_difference, (z - own[i]).lpNorm<Eigen::Infinity>());
    }
    c.timing = measure(alglib_calls, kProblems, [&](int i) {
      alglib_qp.solve(problems[i], z);
      benchmark::DoNotOptimize(z.data());
    });
  }
  const AlglibCase& chosen = cases[0];  // dense IPM: the fastest ALGLIB solver to match

  std::sort(iterations.begin(), iterations.end());
  std::sort(active.begin(), active.end());
  if (json) {
    std::printf(
        "{\"wbc_qp\": {\"own_median_us\": %.3f, \"own_p99_us\": %.3f, \"alglib_median_us\": %.3f, "
        "\"alglib_p99_us\": %.3f, \"alglib_over_own_ratio\": %.3f, "
        "\"max_solution_difference\": %.3g}}\n",
        own_timing.median_us, own_timing.p99_us, chosen.timing.median_us, chosen.timing.p99_us,
        chosen.timing.median_us / own_timing.median_us, chosen.max_difference);
    return 0;
  }
  std::printf("WBC QP: n = %d, %d equalities, %d inequalities, %d seeded stance ticks\n", kN,
              kEqualities, kInequalities, kProblems);
  std::printf(
      "  active inequalities min %d median %d max %d; active-set changes min %d median %d "
      "max %d\n",
      active.front(), active[active.size() / 2], active.back(), iterations.front(),
      iterations[iterations.size() / 2], iterations.back());
  std::printf("  over all ticks %d active friction/normal-force rows, %d active torque limits\n",
              active_friction, active_torque);
  std::printf("  %-18s median %8.2f us   p99 %8.2f us\n", "DenseQpSolver", own_timing.median_us,
              own_timing.p99_us);
  for (const AlglibCase& c : cases) {
    std::printf(
        "  alglib %-11s median %8.2f us   p99 %8.2f us   ratio %6.1f   max |z - z_own| "
        "%.2e   failures %d   max iterations outer %d inner %d\n",
        c.name, c.timing.median_us, c.timing.p99_us, c.timing.median_us / own_timing.median_us,
        c.max_difference, c.failures, c.outer_iterations, c.inner_iterations);
  }
  double z_max = 0.0;
  for (const Eigen::VectorXd& zi : own) z_max = std::max(z_max, zi.lpNorm<Eigen::Infinity>());
  std::printf("  (max |z| %.1f, the contact forces in N; the JSON alglib figures are %s)\n", z_max,
              chosen.name);
  return 0;
}
