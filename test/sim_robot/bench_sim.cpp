// bench_sim: lockstep real-time factor of the simulator with the hold controller in the loop,
// for the quadruped manipulator standing (1 kHz physics) and for the fixed-base arm; by wall time
// and by the thread's CPU time (what one idle core would give on a loaded machine).
//   bench_sim [--json] [--seconds S] [--quick]
// --quick: 0.5 s simulated per case (for the suite); --json: one JSON object on stdout, nothing
// else there.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "sim_test_util.hpp"

namespace {

using namespace tether;
using Clock = std::chrono::steady_clock;

struct Figures {
  double realtime_factor = 0.0;      // simulated time / wall time
  double cpu_realtime_factor = 0.0;  // simulated time / this thread's CPU time (load-independent)
  double step_median_us = 0.0;
  double step_p99_us = 0.0;
  double controller_median_us = 0.0;
};

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double percentileUs(std::vector<double>& samples, double q) {
  const auto index = static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1) + 0.5);
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(index),
                   samples.end());
  return samples[index] * 1e6;
}

Figures run(const SimSettings& settings, double seconds) {
  sim_test::Rig rig(settings);
  for (int i = 0; i < 200; ++i) rig.world.step(rig.hold.torque(rig.world.state()));
  const int steps = static_cast<int>(seconds * settings.rate_hz);
  std::vector<double> step_s(static_cast<std::size_t>(steps));
  std::vector<double> controller_s(static_cast<std::size_t>(steps));
  const Clock::time_point start = Clock::now();
  const double cpu_start = threadCpuSeconds();
  for (int i = 0; i < steps; ++i) {
    const Clock::time_point t0 = Clock::now();
    const Eigen::VectorXd& tau = rig.hold.torque(rig.world.state());
    const Clock::time_point t1 = Clock::now();
    rig.world.step(tau);
    const Clock::time_point t2 = Clock::now();
    controller_s[static_cast<std::size_t>(i)] = std::chrono::duration<double>(t1 - t0).count();
    step_s[static_cast<std::size_t>(i)] = std::chrono::duration<double>(t2 - t1).count();
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpu = threadCpuSeconds() - cpu_start;
  Figures f;
  f.realtime_factor = steps / settings.rate_hz / wall;
  f.cpu_realtime_factor = steps / settings.rate_hz / cpu;
  f.step_median_us = percentileUs(step_s, 0.5);
  f.step_p99_us = percentileUs(step_s, 0.99);
  f.controller_median_us = percentileUs(controller_s, 0.5);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  double seconds = 5.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      seconds = 0.5;
    } else {
      std::fprintf(stderr, "usage: bench_sim [--json] [--seconds S] [--quick]\n");
      return 2;
    }
  }
  const std::pair<const char*, SimSettings> cases[] = {
      {"quadruped_manipulator", sim_test::quadrupedSettings()},
      {"arm_fixed_base", sim_test::armSettings()},
  };
  std::string out = "{";
  for (const auto& [name, settings] : cases) {
    const Figures f = run(settings, seconds);
    if (!json) {
      std::printf(
          "%-22s %.0f Hz physics, %.1f s simulated: real-time factor %.1f (wall), %.1f (CPU), "
          "step median %.1f us, p99 %.1f us, hold controller median %.1f us\n",
          name, settings.rate_hz, seconds, f.realtime_factor, f.cpu_realtime_factor,
          f.step_median_us, f.step_p99_us, f.controller_median_us);
    }
    char buffer[512];
    std::snprintf(buffer, sizeof(buffer),
                  "%s\"%s\": {\"realtime_factor\": %.3f, \"cpu_realtime_factor\": %.3f, "
                  "\"step_median_us\": %.2f, \"step_p99_us\": %.2f, "
                  "\"controller_median_us\": %.2f}",
                  out.size() > 1 ? ", " : "", name, f.realtime_factor, f.cpu_realtime_factor,
                  f.step_median_us, f.step_p99_us, f.controller_median_us);
    out += buffer;
  }
  out += "}";
  if (json) std::printf("%s\n", out.c_str());
  return 0;
}
