// bench_wbc: the whole-body controller's tick on the legged manipulator, split into the policy
// evaluation (u = u_bar + K_aug (x_aug - x_bar_aug)), the QP and the rest (state conversion, the
// reference, the command), from a lockstep run with a moving target (the lockstep MPC solve that
// some ticks trigger is excluded: in real time it runs on its own thread). The policy evaluation
// alone in a tight loop. And the command-to-torque latency in real time: from a target's arrival
// to the end of the first tick that computed torques with it.
//
//   bench_wbc [--json] [--seconds 10] [--quick]
// --quick: 1 s lockstep and 2 s real time (for the suite); --json: one JSON object on stdout,
// nothing else there.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "common/rate_loop.hpp"
#include "test/server/server_test_util.hpp"

namespace tether {
namespace {

struct Stats {
  double median = 0.0, p99 = 0.0;
};
Stats stats(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * v.size()))]};
}

Eigen::Vector3d circle(const Eigen::Vector3d& c, double t, Eigen::Vector3d* v) {
  const double r = 0.08, w = 2.0 * M_PI * 0.25;
  if (v) *v = r * w * Eigen::Vector3d(0.0, std::cos(w * t), std::sin(w * t));
  return c + r * Eigen::Vector3d(0.0, std::sin(w * t), 1.0 - std::cos(w * t));
}

}  // namespace
}  // namespace tether

int main(int argc, char** argv) {
  using namespace tether;
  bool json = false;
  double seconds = 10.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--quick") == 0) {
      seconds = 1.0;
    } else {
      std::fprintf(stderr, "usage: bench_wbc [--json] [--seconds S] [--quick]\n");
      return 2;
    }
  }
  setLogLevel("warn");

  // 1. Lockstep: the tick's parts.
  std::vector<double> policy_us, qp_ms, tick_ms, rest_ms;
  FeedbackPolicy policy;
  ServerSettings settings = test::serverSettingsFor(test::kQuadrupedUrdf);
  {
    test::LockstepRig rig(settings);
    rig.run(0.5);
    const Eigen::Vector3d c = rig.eePosition();
    const double t0 = rig.now();
    rig.run(
        seconds,
        [&](double t) {
          Eigen::Vector3d v;
          const Eigen::Vector3d x = circle(c, t - t0, &v);
          rig.send(x, v);
        },
        [&] {
          const TickRecord& r = rig.server().lastTick();
          if (rig.now() - t0 < 0.5) return;
          policy_us.push_back(r.policy_time * 1e6);
          qp_ms.push_back(r.qp_time * 1e3);
          const double wbc = r.tick_time - r.mpc_time;
          tick_ms.push_back(wbc * 1e3);
          rest_ms.push_back((wbc - r.policy_time - r.qp_time) * 1e3);
        });
    policy = rig.server().mpc()->mpc().plan();
  }

  // 2. The policy evaluation alone.
  const TeleopOcp& ocp = [&]() -> const TeleopOcp& {
    static const LeggedOcp legged =
        buildLeggedOcp(*settings.robot, settings.teleop.legged, ControllerMode::kAugmented);
    return legged.ocp;
  }();
  TeleopPolicyEvaluator evaluator(ControllerMode::kAugmented, ocp.layout);
  Vector x = policy.nominalStates().col(0).head(ocp.layout.base_dim);
  Vector u(policy.inputDim());
  Eigen::Vector3d x_d = policy.nominalStates().col(0).segment<3>(ocp.layout.xdOffset());
  const Eigen::Vector3d v_d(0.0, 0.05, 0.0);
  const double t_mid = 0.5 * (policy.times()(0) + policy.times()(1));
  Vector x_aug(ocp.layout.stateDim());
  std::vector<double> eval_ns;
  for (int rep = 0; rep < 200; ++rep) {
    const auto a = std::chrono::steady_clock::now();
    for (int i = 0; i < 1000; ++i) {
      x_d.y() += 1e-9;
      evaluator.observation(x, {x_d, v_d}, x_aug);  // packed once per tick, as the server does
      evaluator.evaluate(policy, policy.locate(t_mid), x_aug, u);
    }
    const auto b = std::chrono::steady_clock::now();
    eval_ns.push_back(std::chrono::duration<double, std::nano>(b - a).count() / 1000.0);
  }
  volatile double sink = u.sum();
  (void)sink;

  // 3. Real time: command to torque.
  std::vector<double> latency_ms;
  {
    SteadyClock clock;
    InProcessRobot robot(test::simSettingsFor(test::kQuadrupedUrdf), clock);
    TeleopServer server(settings, robot, clock, ClockMode::kRealTime);
    robot.start();
    server.start();
    std::atomic<bool> stop{false};
    constexpr std::size_t kRing = 4096;
    std::vector<std::atomic<TimeNs>> arrival(kRing);
    std::atomic<std::uint64_t> sent{0};
    std::uint64_t last_applied = 0;
    RateLoop* loop_ptr = nullptr;
    RateLoop loop(clock, {.name = "wbc", .period = server.tickPeriod()}, [&](TimeNs) {
      server.tick();
      const std::uint64_t applied = server.lastTick().applied_target_seq;
      if (applied != last_applied && applied > 0 && sent.load() - applied < kRing) {
        latency_ms.push_back(nsToSeconds(clock.now() - arrival[applied % kRing].load()) * 1e3);
      }
      last_applied = applied;
      if (stop.load()) loop_ptr->stop();
    });
    loop_ptr = &loop;
    std::thread wbc([&] { loop.run(); });
    std::this_thread::sleep_for(std::chrono::seconds(1));
    tether_TeleopTarget target{};
    target.frame = tether_FRAME_WORLD;
    target.clutch_engaged = true;
    target.orientation_d[0] = 1.0;
    const Eigen::Vector3d c(0.766, 0.0, 0.981);
    const TimeNs t0 = clock.now();
    // An operator at about 700 Hz, not locked to the WBC's grid.
    while (clock.now() - t0 < secondsToNs(std::max(2.0, 0.5 * seconds))) {
      Eigen::Vector3d v;
      const Eigen::Vector3d x_t = circle(c, nsToSeconds(clock.now() - t0), &v);
      target.seq += 1;
      target.stamp_ns = clock.now();
      for (int i = 0; i < 3; ++i) {
        target.x_d[i] = x_t(i);
        target.v_d[i] = v(i);
      }
      arrival[target.seq % kRing].store(clock.now());
      sent.store(target.seq);
      server.receiveTarget(target, clock.now());
      std::this_thread::sleep_for(std::chrono::microseconds(1400));
    }
    stop.store(true);
    wbc.join();
    server.stop();
    robot.stop();
  }

  const Stats p = stats(policy_us), q = stats(qp_ms), tk = stats(tick_ms), rest = stats(rest_ms),
              e = stats(eval_ns), lat = stats(latency_ms);
  if (json) {
    std::printf(
        "{\"legged_manipulator\": {\"policy_eval_in_tick_median_us\": %.4f, "
        "\"policy_eval_median_us\": "
        "%.4f, \"qp_median_ms\": %.4f, \"qp_p99_ms\": %.4f, \"rest_median_ms\": %.4f, "
        "\"tick_median_ms\": %.4f, \"tick_p99_ms\": %.4f, \"command_to_torque_median_ms\": %.4f, "
        "\"command_to_torque_p99_ms\": %.4f}}\n",
        p.median, e.median * 1e-3, q.median, q.p99, rest.median, tk.median, tk.p99, lat.median,
        lat.p99);
  } else {
    std::printf("bench_wbc: legged manipulator, WBC 400 Hz, %zu lockstep ticks\n", tick_ms.size());
    std::printf("  policy evaluation   median %.3f us, p99 %.3f us (in the tick)\n", p.median,
                p.p99);
    std::printf("  policy evaluation   median %.1f ns (tight loop, %d x %d)\n", e.median, 200,
                1000);
    std::printf("  QP                  median %.3f ms, p99 %.3f ms\n", q.median, q.p99);
    std::printf("  rest                median %.3f ms, p99 %.3f ms\n", rest.median, rest.p99);
    std::printf("  whole tick          median %.3f ms, p99 %.3f ms (without the lockstep MPC)\n",
                tk.median, tk.p99);
    std::printf("  command to torque   median %.3f ms, p99 %.3f ms (real time, %zu targets)\n",
                lat.median, lat.p99, latency_ms.size());
  }
  return 0;
}
