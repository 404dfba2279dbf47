// operator_station: the haptic loop at the operator's device.
//   operator_station --config deploy/operator.yaml --device sim --motion random --seed 3
//                    --duration 20 --record out/op.csv [--trajectory FILE.csv] [--gui]
//                    [--snapshot FILE.png] [--lockstep]

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <opencv2/highgui.hpp>

#include "common/clock.hpp"
#include "common/config.hpp"
#include "common/csv_recorder.hpp"
#include "common/deploy_files.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "operator_station/device/device_factory.hpp"
#include "operator_station/gui/operator_view.hpp"
#include "operator_station/link/dds_operator_link.hpp"
#include "operator_station/link/loopback_spring_wall.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "operator_station/operator_settings.hpp"
#include "protocol/dds_network_cli.hpp"
#include "protocol/impairment_cli.hpp"
#include "protocol/security_cli.hpp"

namespace {

using namespace tether;

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop.store(true);
}

constexpr TimeNs kStatusLinePeriod = 5 * kNsPerSecond;

struct Options {
  std::string config = deployFile("operator.yaml");
  std::string device = "sim";
  std::string base_input;  // "": none
  std::string motion = "random";
  std::uint64_t seed = 1;
  double duration_s = 20.0;
  std::string record;
  std::string trajectory;
  std::string link = "loopback";
  std::string robot = "sim";
  int domain = 0;
  ImpairmentOptions impair;
  SecurityCli security;
  DdsNetworkCli network;
  bool gui = false;
  std::string snapshot;
  bool lockstep = false;
  std::string log_level = "info";
};

std::shared_ptr<HumanOperatorModel> makeHuman(const Options& o, const OperatorSettings& s) {
  const MotionSettings& m = s.motion;
  std::unique_ptr<IntendedTrajectory> trajectory;
  if (!o.trajectory.empty()) {
    trajectory = std::make_unique<SampledTrajectory>(loadTrajectoryCsv(o.trajectory));
  } else if (o.motion == "push") {
    return std::make_shared<HumanOperatorModel>(s.hand, s.push);
  } else if (o.motion == "random") {
    trajectory = makeSmoothRandom(o.seed, m.amplitude_m, m.bandwidth_hz);
  } else if (o.motion == "circle") {
    trajectory = makeCircle(m.circle_radius_m, m.circle_period_s);
  } else if (o.motion == "figure8") {
    trajectory = makeFigureEight(m.figure_eight_size_m, m.figure_eight_period_s);
  } else if (o.motion == "reach") {
    trajectory = makeReachSequence(o.seed, m.reach_radius_m, m.reach_move_s, m.reach_hold_s);
  } else if (o.motion == "zigzag") {
    trajectory = makeZigZag(m.zigzag_amplitude_m, m.zigzag_stroke_s, m.zigzag_advance_m_s);
  } else if (o.motion == "none") {
    return nullptr;
  }
  return std::make_shared<HumanOperatorModel>(s.hand, std::move(trajectory));
}

void printSummary(const HapticLoop& loop, const RateLoop& rate, double elapsed_s,
                  const HapticDevice& device, const DeviceStatus& status) {
  const DurationStats period = rate.periodStats();
  const DurationStats rtt = durationStats(loop.roundTrips());
  const HapticLoopCounters& c = loop.counters();
  std::printf("operator_station summary\n");
  std::printf("  loop          %.1f Hz over %.2f s (%llu ticks, %llu overruns)\n",
              c.ticks / std::max(elapsed_s, 1e-9), elapsed_s,
              static_cast<unsigned long long>(c.ticks),
              static_cast<unsigned long long>(rate.overruns()));
  std::printf("  period        min %.1f us, median %.1f us, p99 %.1f us, max %.1f us%s\n",
              period.min_s * 1e6, period.median_s * 1e6, period.p99_s * 1e6, period.max_s * 1e6,
              rate.realtimeScheduling() ? " (SCHED_FIFO)" : "");
  std::printf("  packets       %llu targets sent, %llu wrenches received\n",
              static_cast<unsigned long long>(c.targets_sent),
              static_cast<unsigned long long>(c.wrenches_received));
  if (rtt.count > 0) {
    std::printf("  round trip    median %.2f ms, p99 %.2f ms, max %.2f ms (%zu echoes)\n",
                rtt.median_s * 1e3, rtt.p99_s * 1e3, rtt.max_s * 1e3, rtt.count);
  }
  std::printf("  force         mean %.3f N, max %.3f N; rendering %s\n",
              c.sum_force_n / std::max<double>(1, c.ticks), c.max_force_n,
              toString(loop.renderer().state()));
  std::printf("  clutch        %llu engagements\n",
              static_cast<unsigned long long>(c.clutch_engagements));
  if (const OperatorPortPassivity* tp = loop.twoPort()) {
    const auto& e = tp->energy();
    const auto& peer = tp->peer();
    std::printf(
        "  two-port      %s; E_in %.3f J, E_out %.3f J, robot's E_in %.3f J (sum of x, y, z); "
        "force cut on %llu ticks\n",
        peer.peerSession() != 0 ? "paired with the robot" : "the robot sends no energy",
        e.in().sum(), e.out().sum(), peer.credited().sum(),
        static_cast<unsigned long long>(tp->limitedTicks()));
  }
  const PassivityController* pc = loop.passivity();
  if (pc != nullptr && (loop.twoPort() == nullptr || pc->activeTicks() > 0)) {
    std::printf("  passivity     E %.4f J, dissipated %.4f J, active %llu ticks\n", pc->energy(),
                pc->dissipated(), static_cast<unsigned long long>(pc->activeTicks()));
  }
  std::printf("  device        %s, forces %s at the end\n", device.name().c_str(),
              toString(status.cause));
}

/// The options that only --link dds takes, refused with the loopback link.
void checkLinkOptions(const Options& o, const OperatorSettings& settings,
                      const LinkImpairment& impairment) {
  if (o.link == "loopback" && (o.security.secure || settings.security.enabled)) {
    throw std::invalid_argument("--secure (or security.enabled) applies to --link dds");
  }
  if (o.link == "loopback" && !o.network.request.empty()) {
    throw std::invalid_argument("--interface and --peer apply to --link dds");
  }
  if (o.link == "loopback" && (impairment.up.active() || impairment.down.active())) {
    throw std::invalid_argument(
        "--impair, --impair-up and --impair-down apply to --link dds "
        "(the loopback peer has its own loopback.one_way_delay_s)");
  }
}

std::unique_ptr<HapticDevice> openDevice(const Options& o, Clock& clock,
                                         OperatorSettings& settings) {
  DeviceRequest request;
  request.spec = o.device;
  if (o.device == "sim") request.human = makeHuman(o, settings);
  settings.loop.hand_always_on = request.human != nullptr;  // the simulated operator never lets go
  if (o.device == "replay") {
    if (o.trajectory.empty())
      throw std::invalid_argument("--device replay needs --trajectory FILE.csv");
    request.replay_trajectory = loadTrajectoryCsv(o.trajectory);
  }
  return makeDevice(clock, settings, std::move(request));
}

std::unique_ptr<OperatorLink> openLink(const Options& o, Clock& clock,
                                       const OperatorSettings& settings,
                                       const LinkImpairment& impairment) {
  if (o.link == "dds") {
    o.network.apply("operator_station", settings.network);
    DdsLinkOptions options{o.domain, o.robot, impairment,
                           o.security.options("operator_station", settings.security)};
    options.rendered_rate_hz = settings.rendered_rate_hz;
    return std::make_unique<DdsOperatorLink>(clock, std::move(options));
  }
  return std::make_unique<LoopbackSpringWall>(clock, settings.loopback);
}

std::unique_ptr<CsvRecorder> openRecorder(const Options& o, HapticLoop& loop) {
  if (o.record.empty()) return nullptr;
  const auto parent = std::filesystem::path(o.record).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  auto recorder = std::make_unique<CsvRecorder>(o.record, HapticLoop::recorderColumns(),
                                                CsvRecorderOptions{.wait_when_full = o.lockstep});
  loop.setRecorder(recorder.get());
  return recorder;
}

int run(const Options& o) {
  setLogLevel(o.log_level);
  OperatorSettings settings = loadOperatorSettings(o.config);
  const LinkImpairment impairment = o.impair.parse();
  checkLinkOptions(o, settings, impairment);
  SteadyClock wall_clock;
  SimClock sim_clock;
  Clock& clock = o.lockstep ? static_cast<Clock&>(sim_clock) : static_cast<Clock&>(wall_clock);

  std::unique_ptr<HapticDevice> device;
  try {
    device = openDevice(o, clock, settings);
  } catch (const std::runtime_error& e) {
    // A vendor library that does not load: one line naming it; nothing was sent, the robot holds.
    std::fprintf(stderr, "operator_station: device %s: %s (nothing sent: the robot holds)\n",
                 o.device.c_str(), e.what());
    return 2;
  }
  std::unique_ptr<OperatorLink> link_owner = openLink(o, clock, settings, impairment);
  OperatorLink& link = *link_owner;
  HapticLoop loop(clock, *device, link, settings.loop);
  std::unique_ptr<BaseInput> base_input;
  if (!o.base_input.empty()) {
    try {
      if (!settings.loop.walk) {
        throw std::invalid_argument(
            "it drives a walking robot's base: set walk.enabled: true in the operator config (and "
            "in the robot's)");
      }
      base_input = makeBaseInput(o.base_input, settings.base_input);
      base_input->open();
    } catch (const std::exception& e) {
      std::fprintf(stderr,
                   "operator_station: --base-input %s: %s (nothing sent: the robot holds)\n",
                   o.base_input.c_str(), e.what());
      return 2;
    }
    loop.setBaseInput(base_input.get());
    std::fprintf(stderr, "operator_station: the base is driven by %s too\n",
                 base_input->name().c_str());
  }
  std::unique_ptr<CsvRecorder> recorder = openRecorder(o, loop);
  OperatorViewScene scene{o.link == "loopback",
                          settings.loopback.wall_point_world,
                          settings.loopback.wall_normal_world,
                          link.describe(),
                          "",
                          true};
  if (o.gui) {
    if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
      throw std::invalid_argument(
          "--gui needs a display (DISPLAY is not set); use --snapshot FILE.png");
    }
    cv::namedWindow("tether operator station", cv::WINDOW_AUTOSIZE);
  }

  std::fprintf(stderr, "operator_station: device %s, link %s, %s clock, %.0f Hz, %.1f s\n",
               device->name().c_str(), link.describe().c_str(), o.lockstep ? "lockstep" : "wall",
               settings.loop.rate_hz, o.duration_s);
  try {
    device->open();
  } catch (const std::exception& e) {
    // A missing vendor library or device: one line naming it; nothing was sent, the robot holds.
    std::fprintf(stderr, "operator_station: device %s: %s (nothing sent: the robot holds)\n",
                 device->name().c_str(), e.what());
    return 2;
  }
  const auto period = static_cast<TimeNs>(1e9 / settings.loop.rate_hz);
  const TimeNs start = clock.now();
  const TimeNs end = start + secondsToNs(o.duration_s);
  RateLoop* rate_ptr = nullptr;
  TimeNs next_gui = start;
  TimeNs next_status_line = start + kStatusLinePeriod;
  RateLoop rate(clock,
                {.name = "haptic",
                 .period = period,
                 .realtime_priority = o.lockstep ? 0 : settings.realtime_priority},
                [&](TimeNs deadline) {
                  loop.tick();
                  if (o.link == "dds" && deadline >= next_status_line) {
                    // The haptic thread's one allocation, every few seconds: the link in words.
                    next_status_line = deadline + kStatusLinePeriod;
                    spdlog::info("operator_station: {}", link.linkStatusLine());
                  }
                  if (g_stop.load() || deadline + period >= end) rate_ptr->stop();
                });
  rate_ptr = &rate;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  if (o.gui) {
    // The window needs the main thread: tick on the rate loop's grid, refresh at 30 Hz.
    while (!g_stop.load() && clock.now() < end) {
      clock.sleepUntil(rate.nextDeadline());
      rate.poll();
      if (clock.now() >= next_gui) {
        scene.link_status = link.linkStatusLine();
        scene.link_up = link.linkUp();
        cv::imshow("tether operator station", renderOperatorView(loop.state(), scene));
        cv::pollKey();
        next_gui += 33'000'000;
      }
    }
  } else if (o.lockstep) {
    while (!g_stop.load() && clock.now() < end) {
      rate.poll();
      sim_clock.advance(period);
    }
  } else {
    rate.run();
  }
  const double elapsed = nsToSeconds(clock.now() - start);
  const DeviceStatus final_status = device->status();
  device->commandForce(Eigen::Vector3d::Zero());
  device->close();
  if (!o.snapshot.empty()) {
    scene.link_status = link.linkStatusLine();
    scene.link_up = link.linkUp();
    saveSnapshot(renderOperatorView(loop.state(), scene), o.snapshot);
  }
  if (recorder) recorder->close();
  printSummary(loop, rate, elapsed, *device, final_status);
  if (o.link == "dds") std::printf("  link          %s\n", link.linkStatusLine().c_str());
  if (const auto* dds = dynamic_cast<const DdsOperatorLink*>(&link)) {
    std::printf("  rendered      %llu samples published on operator_rendered (%.1f Hz)\n",
                static_cast<unsigned long long>(dds->renderedPublished()),
                elapsed > 0 ? static_cast<double>(dds->renderedPublished()) / elapsed : 0.0);
  }
  if (recorder) {
    std::printf("  recorded      %llu rows to %s (%llu dropped)\n",
                static_cast<unsigned long long>(recorder->rowsWritten()), o.record.c_str(),
                static_cast<unsigned long long>(recorder->rowsDropped()));
  }
  if (!o.snapshot.empty()) std::printf("  snapshot      %s\n", o.snapshot.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Tether operator station: the haptic loop at the operator's device"};
  app.add_option("--config", o.config, "operator settings (YAML)");
  app.add_option(
      "--device", o.device,
      "sim | replay | gamepad[:/dev/input/eventN] | forcedimension[:INDEX] | touch[:NAME] | "
      "plugin:PATH[?options]");
  app.add_option("--motion", o.motion, "what the simulated operator does")
      ->check(CLI::IsMember({"random", "circle", "figure8", "reach", "zigzag", "push", "none"}));
  app.add_option("--seed", o.seed, "seed of the random motions");
  app.add_option("--duration", o.duration_s, "seconds to run")->check(CLI::PositiveNumber);
  app.add_option("--record", o.record, "CSV file of every tick");
  app.add_option(
      "--trajectory", o.trajectory,
      "CSV t,x,y,z[,clutch]: the operator's intended motion (sim) or the device motion (replay)");
  app.add_option("--link", o.link,
                 "dds (robot_server over DDS) or loopback (an in-process spring wall)")
      ->check(CLI::IsMember({"dds", "loopback"}));
  app.add_option("--robot", o.robot,
                 "robot name in the topics tether/<robot>/<stream> (--link dds)");
  app.add_option("--domain", o.domain, "DDS domain (--link dds)")->check(CLI::Range(0, 232));
  addImpairmentOptions(app, o.impair);
  addSecurityOptions(app, o.security);
  addDdsNetworkOptions(app, o.network);
  app.add_flag("--gui", o.gui, "show the operator view in a window");
  app.add_option("--snapshot", o.snapshot, "save the final operator view as a PNG");
  app.add_flag("--lockstep", o.lockstep,
               "deterministic: a simulated clock, as fast as the machine runs");
  app.add_option("--base-input", o.base_input,
                 "walking: a second input driving the base, gamepad[:/dev/input/eventN] or "
                 "keyboard (needs walk.enabled in --config)");
  app.add_option("--log-level", o.log_level, logLevelNames());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return run(o);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "operator_station: config %s\n", e.what());
    return 2;
  } catch (const SecurityError& e) {
    std::fprintf(stderr, "operator_station: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "operator_station: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "operator_station: %s\n", e.what());
    return 1;
  }
}
