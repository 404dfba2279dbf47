// Faults we cause ourselves, in real time: two busy threads of other work never put the
// in-process robot into damping or silence (the physics and the WBC run SCHED_FIFO above the MPC);
// a 200 ms SIGSTOP of robot_server mid-push leaves sim_robot's fallback frozen at the measured
// posture, so the force at the F/T sensor spikes to less than 1.5x the steady push (the median of
// three stops).
// Each test first measures what the machine can do and skips, saying why, where it cannot.
// DDS domain 217.

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/rate_loop.hpp"
#include "protocol/control_authority.hpp"
#include "protocol/dds.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/server/operator_stub.hpp"
#include "test/server/server_test_util.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

using WallClock = std::chrono::steady_clock;

double secondsSince(WallClock::time_point start) {
  return std::chrono::duration<double>(WallClock::now() - start).count();
}

/// Median wall time of one physics step of the quadruped's world, unloaded (s).
double medianSimStep() {
  SimWorld world(test::simSettingsFor(test::kQuadrupedUrdf));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(world.numJoints());
  std::vector<double> t;
  for (int k = 0; k < 300; ++k) {
    const auto start = WallClock::now();
    world.step(zero);
    t.push_back(secondsSince(start));
  }
  std::nth_element(t.begin(), t.begin() + 150, t.end());
  return t[150];
}

/// Two threads of other work at normal priority, bounded in time.
class BusyThreads {
 public:
  explicit BusyThreads(double max_s) {
    for (int k = 0; k < 2; ++k) {
      threads_.emplace_back([this, max_s] {
        const auto start = WallClock::now();
        volatile double x = 1.0;
        while (!stop_.load(std::memory_order_relaxed) && secondsSince(start) < max_s) {
          for (int i = 0; i < 10000; ++i) x = x * 1.0000001 + 1e-9;
        }
      });
    }
  }
  ~BusyThreads() {
    stop_.store(true);
    for (std::thread& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

TEST(RealtimeLoad, TwoBusyThreadsNeverPutTheInProcessRobotIntoDampingOrSilence) {
  // What the machine must do: a physics step well inside its 1 ms, a WBC tick inside its 2.5 ms.
  const double sim_step = medianSimStep();
  ServerSettings settings = test::serverSettingsFor(test::kQuadrupedUrdf);
  settings.teleop.mpc.threads = 2;  // deploy/robot.yaml's: the workers that competed
  SteadyClock clock;
  InProcessRobot robot(test::simSettingsFor(test::kQuadrupedUrdf), clock);
  TeleopServer server(settings, robot, clock, ClockMode::kRealTime);
  std::vector<double> tick_times;
  tick_times.reserve(20000);
  robot.start();
  server.start();
  RateLoop wbc(clock, {.name = "wbc", .period = server.tickPeriod(), .realtime_priority = 80},
               [&](TimeNs) {
                 server.tick();
                 if (tick_times.size() < tick_times.capacity()) {
                   tick_times.push_back(server.lastTick().tick_time);
                 }
               });
  std::thread wbc_thread([&] { wbc.run(); });
  std::this_thread::sleep_for(std::chrono::seconds(2));  // the first policy, the stance settled
  const ServerCounters before = server.counters();
  const std::uint64_t steps_before = robot.steps();
  const std::uint64_t published_before = server.mpc()->numPublished();
  const auto start = WallClock::now();
  {
    const BusyThreads load(25.0);
    std::this_thread::sleep_for(std::chrono::seconds(20));
  }
  const double run_s = secondsSince(start);
  const ServerCounters c = server.counters();
  const double wbc_hz = static_cast<double>(c.ticks - before.ticks) / run_s;
  const double sim_hz = static_cast<double>(robot.steps() - steps_before) / run_s;
  const double mpc_hz =
      static_cast<double>(server.mpc()->numPublished() - published_before) / run_s;
  wbc.stop();
  wbc_thread.join();
  server.stop();
  robot.stop();
  std::nth_element(tick_times.begin(), tick_times.begin() + tick_times.size() / 2,
                   tick_times.end());
  const double tick_median = tick_times[tick_times.size() / 2];
  std::printf(
      "load (2 busy threads, %.1f s): WBC %.1f Hz (SCHED_FIFO %s, tick median %.0f us), physics "
      "%.1f Hz (step median %.0f us unloaded, %llu late, %llu dropped), MPC %.1f Hz; dampings "
      "%llu, state losses %llu, stale-state ticks %llu\n",
      run_s, wbc_hz, wbc.realtimeScheduling() ? "yes" : "no", tick_median * 1e6, sim_hz,
      sim_step * 1e6, static_cast<unsigned long long>(robot.lateSteps()),
      static_cast<unsigned long long>(robot.droppedSteps()), mpc_hz,
      static_cast<unsigned long long>(c.dampings - before.dampings),
      static_cast<unsigned long long>(c.state_losses - before.state_losses),
      static_cast<unsigned long long>(c.stale_states - before.stale_states));
  if (sim_step > 0.5e-3 || tick_median > 0.5 * nsToSeconds(server.tickPeriod())) {
    GTEST_SKIP() << "this machine steps the physics in " << sim_step * 1e6
                 << " us (needs < 500 us of its 1 ms) and ticks the WBC in " << tick_median * 1e6
                 << " us (needs < half its period): it cannot run them in real time";
  }
  EXPECT_EQ(c.dampings, 0u);
  EXPECT_EQ(c.state_losses, 0u);
  EXPECT_GT(wbc_hz, 0.95 * settings.wbc.rate_hz);
  EXPECT_GT(sim_hz, 950.0);
}

// ---- SIGSTOP of robot_server mid-push (real processes over DDS) ----

std::string outPath(const std::string& name) {
  return std::string(TETHER_SOURCE_DIR) + "/build/test-output-" + name + ".log";
}

struct ForceSample {
  double t;  // s since the test's start
  double fz;
};

TEST(RealtimeFault, ASigstopOfTheServerMidPushSpikesTheForceLessThanHalfAgainTheSteadyPush) {
  const std::string sim_log = outPath("sim_robot_sigstop");
  const std::string server_log = outPath("robot_server_sigstop");
  // deploy/sim.yaml's block as in the demo: the end-effector pushes down on its top.
  test::ChildProcess sim({TETHER_SIM_ROBOT_EXE, "--dds", "--domain", "217", "--robot-name", "sim",
                          "--hold", "--duration", "60"},
                         false, sim_log);
  test::ChildProcess server({TETHER_REAL_ROBOT_SERVER_EXE, "--sim", "dds", "--domain", "217",
                             "--duration", "60", "--hold-on-exit", "0.2"},
                            false, server_log);
  // What the state reader's callback writes to outlives the reader (declared first, destroyed
  // last): Cyclone's thread may call it until the reader is deleted.
  const auto t0 = WallClock::now();
  std::mutex mutex;
  std::vector<ForceSample> forces;
  forces.reserve(200000);
  Participant participant(217);
  Topic<tether_TeleopTarget> target_topic(participant, "sim");
  Topic<tether_RobotStatus> status_topic(participant, "sim");
  Topic<tether_RobotState> state_topic(participant, "sim");
  Writer<tether_TeleopTarget> targets(participant, target_topic);
  Reader<tether_RobotStatus> statuses(participant, status_topic);
  Reader<tether_RobotState> states(participant, state_topic);
  SteadyClock clock;
  ControlClient control(participant, "sim", "test_operator", clock);
  states.onData([&](const tether_RobotState& s, const dds_sample_info_t&) {
    std::lock_guard<std::mutex> lock(mutex);
    if (forces.size() < forces.capacity())
      forces.push_back({secondsSince(t0), s.ft_force_world[2]});
  });

  tether_RobotStatus status{};
  ASSERT_TRUE(test::waitFor(
      [&] {
        statuses.takeLatest(status);
        return status.seq > 0 && status.policy_age_s >= 0.0 &&
               status.ee_pose_world.position[2] > 0.3;
      },
      25.0))
      << test::logText(server_log) << test::logText(sim_log);
  control.acquire();
  // Over the block's top (z 0.4 m) at x 0.9, then 3 cm into it (the soft contact: 3e4 N/m).
  const double above[3] = {0.9, 0.0, 0.45}, pressed[3] = {0.9, 0.0, 0.37};
  auto force_mean = [&](double from, double to) {
    std::lock_guard<std::mutex> lock(mutex);
    double sum = 0.0;
    int n = 0;
    for (const ForceSample& f : forces) {
      if (f.t >= from && f.t < to) {
        sum += f.fz;
        ++n;
      }
    }
    return n > 0 ? sum / n : std::nan("");
  };
  // The spike over a window after t_stop, judged on the force's 20 ms mean as a force/torque
  // sensor's filter sees it: the soft contact's step-to-step chatter at 1 kHz averages out, a pull
  // to another posture lasts far longer (a 118 N pull seen once lasted over 100 ms).
  auto spike_after = [&](double t_stop, double free_fz, double window, double& t_peak) {
    std::lock_guard<std::mutex> lock(mutex);
    double spike = 0.0, sum = 0.0;
    std::size_t first = 0;
    for (std::size_t i = 0; i < forces.size(); ++i) {
      sum += forces[i].fz;
      while (forces[first].t < forces[i].t - 0.02) sum -= forces[first++].fz;
      const ForceSample& f = forces[i];
      if (f.t < t_stop || f.t >= t_stop + window) continue;
      const double excess = std::abs(sum / static_cast<double>(i - first + 1) - free_fz);
      if (excess > spike) t_peak = f.t - t_stop;
      spike = std::max(spike, excess);
    }
    return spike;
  };
  auto print_trace = [&](double t_stop, double free_fz) {
    std::lock_guard<std::mutex> lock(mutex);
    std::printf("    |F_z - free| every 50 ms from 0.5 s before:");
    for (double from = t_stop - 0.5; from < t_stop + 1.5; from += 0.05) {
      double peak = 0.0;
      for (const ForceSample& f : forces) {
        if (f.t >= from && f.t < from + 0.05) peak = std::max(peak, std::abs(f.fz - free_fz));
      }
      std::printf(" %.1f", peak);
    }
    std::printf("\n");
  };
  // Three stops, each judged against the push it interrupted (its mean over the 2 s before), over
  // the resume's window: the 200 ms stop, the target's blend back in (0.5 s) and as long again to
  // settle. A step into the contact on resuming (the old plan's torques at once) spikes every
  // stop alike; a hiccup of this shared machine's scheduler that wanders the push for a moment
  // spoils one at most, so the median is judged.
  constexpr int kStops = 3;
  constexpr double kWindow = 1.2;  // s after the stop
  double free_fz = 0.0;
  std::vector<double> ratios;
  double first_push = 0.0;
  {
    // Over the block (5 s at 500 Hz), then the push.
    {
      const test::TargetStreamer stream(targets, above);
      std::this_thread::sleep_for(std::chrono::seconds(5));
    }
    const double now_s = secondsSince(t0);
    free_fz = force_mean(now_s - 1.0, now_s);
    const test::TargetStreamer stream(targets, pressed);
    std::this_thread::sleep_for(std::chrono::seconds(8));  // the push settles
    for (int k = 0; k < kStops; ++k) {
      if (k > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1800));  // settles again
      const double t_stop = secondsSince(t0);
      const double push = force_mean(t_stop - 2.0, t_stop) - free_fz;
      if (k == 0) first_push = push;
      kill(server.pid(), SIGSTOP);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      kill(server.pid(), SIGCONT);
      std::this_thread::sleep_for(std::chrono::seconds(2));
      double t_peak = 0.0;
      const double spike = spike_after(t_stop, free_fz, kWindow, t_peak);
      ratios.push_back(push != 0.0 ? spike / std::abs(push) : 0.0);
      std::printf("  stop %d: push %.1f N, peak %.1f N %.3f s after the stop: ratio %.2f\n", k + 1,
                  push, spike, t_peak, ratios.back());
      print_trace(t_stop, free_fz);
    }
  }
  statuses.takeLatest(status);
  const double mpc_hz = status.mpc_rate_hz;
  server.terminate();
  const int server_code = server.wait(15.0);
  sim.terminate();
  sim.wait(10.0);
  const std::string sim_out = test::logText(sim_log);
  const bool fell_back = sim_out.find("no valid joint command") != std::string::npos;
  std::vector<double> sorted = ratios;
  std::sort(sorted.begin(), sorted.end());
  const double median_ratio = sorted[sorted.size() / 2];
  std::printf(
      "SIGSTOP 200 ms mid-push, %d times: steady push %.1f N (free %.1f N), median ratio of the "
      "peak over %.1f s after to the push %.2f (worst %.2f); sim_robot fell back: %s; MPC %.1f "
      "Hz\n",
      kStops, first_push, free_fz, kWindow, median_ratio, sorted.back(), fell_back ? "yes" : "no",
      mpc_hz);
  EXPECT_EQ(server_code, 0) << test::logText(server_log);
  if (mpc_hz < 20.0) {
    GTEST_SKIP() << "the MPC runs at " << mpc_hz
                 << " Hz here (needs > 20 Hz to push steadily): this machine cannot run it";
  }
  ASSERT_GT(std::abs(first_push), 5.0) << "no steady push to judge against";
  EXPECT_TRUE(fell_back) << "the stop did not reach sim_robot's fallback: " << sim_out;
  EXPECT_LT(median_ratio, 1.5);
}

}  // namespace
}  // namespace tether
