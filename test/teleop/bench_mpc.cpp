// bench_mpc: replays a scripted teleoperation target stream (a figure-eight of the end-effector
// target) through the real-time-iteration MPC of the legged manipulator (deploy/robots/
// quadruped_manipulator; 1 and 2 threads, and walking: trotting forward with walk.enabled) and of
// the fixed-base arm (deploy/robots/arm_fixed_base),
// with the MPC settings of deploy/robot.yaml, and prints the MPC cycle time per call.
// So that the figures compare across machines, each case also times, in the same run, one dense
// GEMM C = A B (Eigen, double, n x n with n the case's augmented state dimension: the size of the
// Riccati recursion's products) and prints the cycle time over it: mpc_cycle_over_gemm.
//   bench_mpc [--json] [--calls N] [--quick] [--config robot.yaml]
// --quick: 20 calls per case (for the suite). --json prints {"<case>": {"median_ms": ..,
// "p99_ms": .., "rate_hz": .., "gemm_n": .., "gemm_us": .., "mpc_cycle_over_gemm": ..}} on stdout
// and nothing else.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "common/deploy_files.hpp"
#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_policy.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"

namespace tether {
namespace {

struct Figures {
  double median_ms = 0.0;
  double p99_ms = 0.0;
  double rate_hz = 0.0;
  double mean_iterations = 0.0;
  double lq_ms = 0.0, riccati_ms = 0.0, line_search_ms = 0.0, rollouts = 0.0;  // means per call
  int gemm_n = 0;                    // the augmented state dimension
  double gemm_us = 0.0;              // one gemm_n x gemm_n GEMM, timed in the same run
  double mpc_cycle_over_gemm = 0.0;  // median cycle time / gemm_us
};

/// One n x n GEMM (C = A B, double) [us]: the median over batches of at least about 2 ms each.
double gemmMicroseconds(int n) {
  const Matrix a = Matrix::Random(n, n), b = Matrix::Random(n, n);
  Matrix c = Matrix::Zero(n, n);
  const double flops = 2.0 * n * n * n;
  const int per_batch = std::max(1, static_cast<int>(2e6 / flops));  // ~2 ms at 1 GFLOP/s
  std::vector<double> us;
  for (int batch = 0; batch < 51; ++batch) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < per_batch; ++i) {
      c.noalias() = a * b;
      benchmark::DoNotOptimize(c.data());
      benchmark::ClobberMemory();
    }
    const auto stop = std::chrono::steady_clock::now();
    if (batch > 0) {  // the first batch warms the caches
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count() / per_batch);
    }
  }
  std::sort(us.begin(), us.end());
  return us[us.size() / 2];
}

/// The operator's target: a figure-eight of 0.1 m around the nominal end-effector position.
void scriptedTarget(const Eigen::Vector3d& center, double t, Eigen::Vector3d& x_d,
                    Eigen::Vector3d& v_d) {
  const double w = 2.0 * 3.14159265358979 * 0.4;
  x_d = center + Eigen::Vector3d(0.05 * std::sin(w * t), 0.1 * std::sin(0.5 * w * t),
                                 0.05 * std::sin(w * t + 0.5));
  v_d = Eigen::Vector3d(0.05 * w * std::cos(w * t), 0.05 * w * std::cos(0.5 * w * t),
                        0.05 * w * std::cos(w * t + 0.5));
}

Figures run(const TeleopOcp& ocp, const TeleopMpcSettings& settings, int calls) {
  const MpcSettings mpc_settings = settings.toMpcSettings();
  RealTimeIterationMpc mpc(ocp.problem, mpc_settings,
                           ocp.coldStartInputs(mpc_settings.solver.num_nodes));
  TeleopPolicyEvaluator evaluator(settings.mode, ocp.layout);
  const int n = ocp.layout.base_dim;
  const Eigen::Vector3d center = ocp.eePosition(ocp.x_nominal);
  Vector x = ocp.x_nominal, x_aug(ocp.layout.stateDim()), x_bar(ocp.layout.stateDim());
  Eigen::Vector3d x_d, v_d;
  std::vector<double> ms;
  ms.reserve(static_cast<std::size_t>(calls));
  double iterations = 0.0, lq = 0.0, riccati = 0.0, line_search = 0.0, rollouts = 0.0;
  const double call_period = 0.015;  // s of robot time between MPC calls (the paper: ~70 Hz)
  for (int k = 0; k <= calls; ++k) {
    const double t = k * call_period;
    scriptedTarget(center, t, x_d, v_d);
    evaluator.observation(x, {x_d, v_d}, x_aug);
    const auto start = std::chrono::steady_clock::now();
    const SolverResult& result = mpc.update(t, x_aug);
    const auto stop = std::chrono::steady_clock::now();
    if (k > 0) {  // the first call is the cold start
      ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
      iterations += result.iterations;
      for (const IterationInfo& info : result.history) {
        lq += info.lq_ms;
        riccati += info.riccati_ms;
        line_search += info.line_search_ms;
        rollouts += info.rollouts;
      }
    }
    // The robot tracks the plan perfectly: the next measured state is the plan's.
    mpc.plan().nominalState(t + call_period, x_bar);
    x = x_bar.head(n);
  }
  std::sort(ms.begin(), ms.end());
  Figures f;
  f.median_ms = ms[ms.size() / 2];
  f.p99_ms = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * ms.size()))];
  f.rate_hz = 1000.0 / f.median_ms;
  const double count = static_cast<double>(ms.size());
  f.mean_iterations = iterations / count;
  f.lq_ms = lq / count;
  f.riccati_ms = riccati / count;
  f.line_search_ms = line_search / count;
  f.rollouts = rollouts / count;
  f.gemm_n = ocp.layout.stateDim();
  f.gemm_us = gemmMicroseconds(f.gemm_n);
  f.mpc_cycle_over_gemm = 1e3 * f.median_ms / f.gemm_us;
  return f;
}

}  // namespace
}  // namespace tether

int main(int argc, char** argv) {
  using namespace tether;
  bool json = false;
  int calls = 200;
  std::string config = projectFile("deploy/robot.yaml");
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--calls") == 0 && i + 1 < argc) {
      calls = std::max(10, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      calls = 20;
    } else if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) {
      config = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: bench_mpc [--json] [--calls N] [--quick] [--config robot.yaml]\n");
      return 2;
    }
  }
  // Each case on its own robot, whichever robot the file's server section names.
  const ServerSettings server = loadServerSettings(config);
  const TeleopSettings& settings = server.teleop;
  const RobotSetup quadruped = loadRobotSetup(shippedRobotUrdf("quadruped_manipulator"), "");
  const LeggedOcp legged = buildLeggedOcp(quadruped, settings.legged, settings.mpc.mode);
  // Walking (walk.enabled): trotting forward at 0.3 m/s, the swing paths and base terms active.
  WalkSettings walk = server.walk;
  walk.enabled = true;
  const LeggedOcp walking = buildLeggedOcp(quadruped, settings.legged, settings.mpc.mode, walk);
  WalkPlan plan;
  plan.trot = GaitWindow{0.0};
  plan.base.rate << 0.3, 0.0, 0.0;
  plan.goal << 10.0, 0.0, 0.0;
  for (int k = 0; k < walking.walk->model().num_feet; ++k) {
    const Eigen::Vector2d xy = walking.walk->model().foot_offset[k];
    plan.foot_start[k] = Eigen::Vector3d(xy.x(), xy.y(), 0.02);
  }
  walking.walk->publish(plan);
  const TeleopOcp arm = buildArmOcp(loadRobotSetup(shippedRobotUrdf("arm_fixed_base"), ""),
                                    settings.arm, settings.mpc.mode);

  struct Case {
    const char* name;
    const TeleopOcp* ocp;
    int threads;
  };
  const Case cases[] = {{"legged_manipulator_1thread", &legged.ocp, 1},
                        {"legged_manipulator_2threads", &legged.ocp, 2},
                        {"legged_walking_1thread", &walking.ocp, 1},
                        {"arm", &arm, 1}};
  std::string out = "{";
  for (const Case& c : cases) {
    TeleopMpcSettings s = settings.mpc;
    s.threads = c.threads;
    const Figures f = run(*c.ocp, s, calls);
    if (json) {
      char buf[384];
      std::snprintf(buf, sizeof(buf),
                    "%s\"%s\": {\"median_ms\": %.4f, \"p99_ms\": %.4f, \"rate_hz\": %.2f, "
                    "\"gemm_n\": %d, \"gemm_us\": %.4f, \"mpc_cycle_over_gemm\": %.1f}",
                    out.size() > 1 ? ", " : "", c.name, f.median_ms, f.p99_ms, f.rate_hz, f.gemm_n,
                    f.gemm_us, f.mpc_cycle_over_gemm);
      out += buf;
    } else {
      std::printf(
          "%-28s mode %s, horizon %.2f s, %d nodes, %d iteration(s)/call, %d thread(s): "
          "median %.3f ms, p99 %.3f ms, %.1f Hz\n    per call (means): %.2f iterations, LQ "
          "approximation %.3f ms, Riccati %.3f ms, line search %.3f ms (%.2f rollouts)\n"
          "    one %dx%d GEMM (augmented state) %.3f us: cycle / GEMM %.0f\n",
          c.name, controllerModeName(s.mode), s.horizon, s.numNodes(), s.iterations_per_call,
          c.threads, f.median_ms, f.p99_ms, f.rate_hz, f.mean_iterations, f.lq_ms, f.riccati_ms,
          f.line_search_ms, f.rollouts, f.gemm_n, f.gemm_n, f.gemm_us, f.mpc_cycle_over_gemm);
    }
  }
  if (json) std::printf("%s}\n", out.c_str());
  return 0;
}
