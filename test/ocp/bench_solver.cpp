// bench_solver: the building blocks of an MPC cycle, timed on a synthetic dense system.
// System: DenseTanhSystem (test_systems.hpp): dx/dt = -3 x + 0.5 W tanh(S x + T u) + B0 u with
// random N(0, 1/n) matrices (fixed seed), RK4 over dt = 15 ms, dense Jacobians; quadratic tracking
// cost and a relaxed-barrier bound on every input. Figures are medians over repetitions.
// Usage: bench_solver [--json] [--repeats R] [--quick]
// --quick: 3 repetitions, the scaling at N = 25 and 50 only, a tenth of the policy evaluations (for
// the suite); --json: one JSON object on stdout, nothing else there.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "robot_server/ocp/ddp_solver.hpp"
#include "test/ocp/test_systems.hpp"

namespace tether {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct Timing {
  double median_ms = 0.0;
  double min_ms = 0.0;
};

template <typename F>
Timing timeMs(int repeats, F&& f) {
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(repeats));
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    f();
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return {median(times), *std::min_element(times.begin(), times.end())};
}

std::shared_ptr<OptimalControlProblem> makeProblem(int nx, int nu) {
  auto system = std::make_shared<DiscretizedSystem>(
      std::make_shared<test::DenseTanhSystem>(nx, nu, 2024), Integrator::kRk4);
  auto problem = std::make_shared<OptimalControlProblem>(system);
  problem->addStageCost("track", std::make_shared<QuadraticStageCost>(
                                     Matrix::Identity(nx, nx), Matrix::Identity(nu, nu) * 0.1,
                                     Vector::Constant(nx, 0.3), Vector::Zero(nu)));
  problem->addTerminalCost("final",
                           std::make_shared<QuadraticTerminalCost>(Matrix::Identity(nx, nx) * 10.0,
                                                                   Vector::Constant(nx, 0.3)));
  Matrix D(2 * nu, nu);
  D << Matrix::Identity(nu, nu), -Matrix::Identity(nu, nu);
  problem->addInequality("input_box",
                         std::make_shared<LinearStateInputConstraint>(
                             Matrix::Zero(2 * nu, nx), D, Vector::Constant(2 * nu, 2.0)),
                         RelaxedBarrier{1e-2, 1e-2});
  return problem;
}

struct Figures {
  Timing lq, riccati, rollout, iteration;
};

Figures measure(int nx, int nu, int N, int threads, int repeats) {
  SolverSettings settings;
  settings.num_nodes = N;
  settings.horizon = 0.015 * N;
  settings.num_threads = threads;
  DdpSolver solver(makeProblem(nx, nu), settings);
  const Vector x0 = Vector::Constant(nx, -0.2);
  solver.solve(0.0, x0, Matrix::Zero(nu, N));  // converge a little: a realistic nominal
  Figures f{};
  f.lq = timeMs(repeats, [&] { solver.computeLqApproximation(); });
  f.riccati = timeMs(repeats, [&] { solver.backwardPass(0.0); });
  f.rollout = timeMs(repeats, [&] { solver.rolloutCandidate(0.5); });
  FeedbackPolicy policy;
  solver.fillPolicy(policy);
  f.iteration = timeMs(repeats, [&] {
    solver.initialize(0.0, x0, policy);
    solver.iterate(1);
  });
  return f;
}

struct Case {
  std::string name;
  std::vector<std::pair<std::string, double>> figures;
};

}  // namespace
}  // namespace tether

int main(int argc, char** argv) {
  using namespace tether;
  bool json = false;
  int repeats = 21;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
      repeats = 3;
    } else {
      std::fprintf(stderr,
                   "bench_solver: unknown argument '%s'\nusage: bench_solver [--json] "
                   "[--repeats R] [--quick]\n",
                   argv[i]);
      return 2;
    }
  }
  std::vector<Case> cases;
  const int sizes[2][3] = {{36, 30, 67}, {12, 6, 100}};
  for (const auto& s : sizes) {
    for (int threads : {1, 2}) {
      const Figures f = measure(s[0], s[1], s[2], threads, repeats);
      cases.push_back({"lq_" + std::to_string(s[0]) + "x" + std::to_string(s[1]) + "x" +
                           std::to_string(s[2]) + "_t" + std::to_string(threads),
                       {{"lq_ms", f.lq.median_ms},
                        {"riccati_ms", f.riccati.median_ms},
                        {"rollout_ms", f.rollout.median_ms},
                        {"iteration_ms", f.iteration.median_ms},
                        {"lq_min_ms", f.lq.min_ms},
                        {"riccati_min_ms", f.riccati.min_ms},
                        {"rollout_min_ms", f.rollout.min_ms}}});
    }
  }
  // Scaling in N at 36 x 30, 2 threads: per-node times should stay flat (linear total). The
  // per-node figures use the fastest repetition, the least disturbed by other load.
  double riccati_per_node_first = 0.0, lq_per_node_first = 0.0;
  const std::vector<int> horizons =
      quick ? std::vector<int>{25, 50} : std::vector<int>{25, 50, 100, 200};
  for (int N : horizons) {
    const Figures f = measure(36, 30, N, 2, repeats);
    const double riccati_per_node = 1e3 * f.riccati.min_ms / N;
    const double lq_per_node = 1e3 * f.lq.min_ms / N;
    if (N == 25) {
      riccati_per_node_first = riccati_per_node;
      lq_per_node_first = lq_per_node;
    }
    cases.push_back({"scaling_36x30_N" + std::to_string(N) + "_t2",
                     {{"lq_ms", f.lq.median_ms},
                      {"riccati_ms", f.riccati.median_ms},
                      {"rollout_ms", f.rollout.median_ms},
                      {"lq_per_node_us", lq_per_node},
                      {"riccati_per_node_us", riccati_per_node},
                      {"rollout_per_node_us", 1e3 * f.rollout.min_ms / N},
                      {"riccati_per_node_vs_N25_ratio", riccati_per_node / riccati_per_node_first},
                      {"lq_per_node_vs_N25_ratio", lq_per_node / lq_per_node_first}}});
  }
  // Policy evaluation as the WBC does it: 36 states, 30 inputs, 68 nodes, between nodes.
  {
    FeedbackPolicy policy(36, 30, 68);
    for (int n = 0; n < 68; ++n) policy.times()(n) = 0.015 * n;
    policy.nominalStates() = test::randomMatrix(36, 68, 1);
    policy.nominalInputs() = test::randomMatrix(30, 68, 2);
    policy.gains() = test::randomMatrix(30, 36 * 68, 3);
    const Vector x = test::randomMatrix(36, 1, 4);
    const Vector x_aug = test::randomMatrix(6, 1, 5);
    const int aug[6] = {30, 31, 32, 33, 34, 35};
    Vector u(30);
    const int evaluations = quick ? 2000 : 20000;
    const Timing full = timeMs(repeats, [&] {
      for (int i = 0; i < evaluations; ++i) {
        policy.evaluate(0.0001 * (i % 10000), x, u);
        benchmark::DoNotOptimize(u.data());
        benchmark::ClobberMemory();
      }
    });
    const Timing subset = timeMs(repeats, [&] {
      for (int i = 0; i < evaluations; ++i) {
        policy.evaluateSubset(0.0001 * (i % 10000), aug, x_aug, u);
        benchmark::DoNotOptimize(u.data());
        benchmark::ClobberMemory();
      }
    });
    cases.push_back({"policy_36x30",
                     {{"evaluate_us", 1e3 * full.median_ms / evaluations},
                      {"evaluate_subset6_us", 1e3 * subset.median_ms / evaluations}}});
  }
  if (json) {
    std::printf("{");
    for (std::size_t c = 0; c < cases.size(); ++c) {
      std::printf("%s\"%s\": {", c == 0 ? "" : ", ", cases[c].name.c_str());
      for (std::size_t i = 0; i < cases[c].figures.size(); ++i) {
        std::printf("%s\"%s\": %.6g", i == 0 ? "" : ", ", cases[c].figures[i].first.c_str(),
                    cases[c].figures[i].second);
      }
      std::printf("}");
    }
    std::printf("}\n");
    return 0;
  }
  std::printf("bench_solver: medians of %d repetitions (RK4, dense synthetic system)\n", repeats);
  for (const Case& c : cases) {
    std::printf("%-28s", c.name.c_str());
    for (const auto& [name, value] : c.figures) std::printf("  %s %.4g", name.c_str(), value);
    std::printf("\n");
  }
  return 0;
}
