// bench_model: rigid-body algorithm timings on the quadruped manipulator (floating base, nv = 24),
// median over many batches. --json prints {"<case>": {"median_us": x, "p90_us": y}} on stdout and
// nothing else; --quick times a tenth of the batches (for the suite).
//   bench_model [--quick] [--json]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "tether_source_paths.hpp"

namespace {

using namespace tether;

struct Figures {
  std::string name;
  double median_us;
  double p90_us;
};

/// Times `call` in batches over a fixed set of random states; per-call microseconds.
template <typename Call>
Figures measure(const std::string& name, int batches, Call&& call) {
  constexpr int kCallsPerBatch = 16;
  std::vector<double> per_call_us(static_cast<std::size_t>(batches));
  for (int warmup = 0; warmup < batches; ++warmup) call(warmup);
  for (int b = 0; b < batches; ++b) {
    const auto start = std::chrono::steady_clock::now();
    for (int c = 0; c < kCallsPerBatch; ++c) call(b * kCallsPerBatch + c);
    const auto stop = std::chrono::steady_clock::now();
    per_call_us[static_cast<std::size_t>(b)] =
        std::chrono::duration<double, std::micro>(stop - start).count() / kCallsPerBatch;
  }
  std::sort(per_call_us.begin(), per_call_us.end());
  const auto n = static_cast<std::size_t>(batches);
  return Figures{name, per_call_us[n / 2], per_call_us[n * 9 / 10]};
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int batches = 1001;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      batches = 101;
    } else {
      std::fprintf(stderr,
                   "bench_model: unknown argument '%s' (usage: bench_model [--quick] [--json])\n",
                   argv[i]);
      return 2;
    }
  }
  const RobotModel model = RobotModel::fromUrdf(
      std::string(TETHER_SOURCE_DIR) + "/deploy/robots/quadruped_manipulator.urdf",
      BaseType::kFloating);
  RobotData data(model);

  constexpr int kStates = 64;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::VectorXd> qs, vs, as;
  for (int i = 0; i < kStates; ++i) {
    Eigen::VectorXd q = model.nominal_configuration, v(model.nv), a(model.nv);
    for (int j = 0; j < model.nv; ++j) {
      q(j) += 0.3 * unit(rng);
      v(j) = unit(rng);
      a(j) = unit(rng);
    }
    qs.push_back(q);
    vs.push_back(v);
    as.push_back(a);
  }

  std::vector<Figures> figures;
  figures.push_back(measure("fk_jacobians", batches, [&](int i) {
    computeFrameJacobians(model, data, qs[i % kStates]);
    benchmark::DoNotOptimize(data.frame_jacobian.back().data());
  }));
  figures.push_back(measure("crba", batches, [&](int i) {
    benchmark::DoNotOptimize(crba(model, data, qs[i % kStates]).data());
  }));
  figures.push_back(measure("rnea", batches, [&](int i) {
    benchmark::DoNotOptimize(
        rnea(model, data, qs[i % kStates], vs[i % kStates], as[i % kStates]).data());
  }));
  figures.push_back(measure("ccrba", batches, [&](int i) {
    benchmark::DoNotOptimize(ccrba(model, data, qs[i % kStates], vs[i % kStates]).data());
  }));

  if (json) {
    std::printf("{");
    for (std::size_t i = 0; i < figures.size(); ++i) {
      std::printf("%s\"%s\": {\"median_us\": %.4f, \"p90_us\": %.4f}", i > 0 ? ", " : "",
                  figures[i].name.c_str(), figures[i].median_us, figures[i].p90_us);
    }
    std::printf("}\n");
    return 0;
  }
  std::printf("quadruped_manipulator, floating base: nq = nv = %d, %d bodies, %d frames\n",
              model.nv, model.numBodies(), model.numFrames());
  for (const Figures& f : figures) {
    std::printf("  %-14s median %8.3f us   p90 %8.3f us\n", f.name.c_str(), f.median_us, f.p90_us);
  }
  return 0;
}
