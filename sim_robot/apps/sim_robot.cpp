// sim_robot: the Bullet simulation of the robot, paced by the wall clock. With --dds it serves
// the robot interface (publishes RobotState, applies JointCommand); with --hold the bring-up
// controller keeps the robot at its nominal pose, and is the fallback when commands stop: frozen
// at the posture measured then (PD + gravity compensation, as a drive does), never the nominal.
// Every report interval it logs the real-time factor, late steps and step compute time. --snapshot
// saves the last frame.
//
//   sim_robot --hold --duration 10 --snapshot stand.png
//   sim_robot --urdf my_robot.urdf [--profile my_robot.profile.yaml] --hold
//
// --urdf takes the robot from its profile (--profile, else <urdf stem>.profile.yaml next to it,
// else everything inferred) instead of the config's robot section; the scene and physics stay.

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "common/clock.hpp"
#include "common/config.hpp"
#include "common/deploy_files.hpp"
#include "common/log.hpp"
#include "common/model/robot_model.hpp"
#include "common/model/robot_profile.hpp"
#include "common/model/robot_profile_log.hpp"
#include "common/model/robot_setup.hpp"
#include "common/rate_loop.hpp"
#include "protocol/dds_network_cli.hpp"
#include "protocol/security.hpp"
#include "protocol/security_cli.hpp"
#include "sim_robot/dds_robot_interface.hpp"
#include "sim_robot/hold_controller.hpp"
#include "sim_robot/realtime_pacer.hpp"
#include "sim_robot/robot_state_conversion.hpp"
#include "sim_robot/sim_config.hpp"
#include "sim_robot/sim_world.hpp"
#include "sim_robot/snapshot.hpp"

#include <opencv2/highgui.hpp>

namespace {

using namespace tether;

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop.store(true);
}

struct Options {
  std::string config = deployFile("sim.yaml");
  std::string urdf;
  std::string profile;
  std::string base;
  double rate_hz = 0.0;
  bool hold = false;
  double duration_s = 0.0;
  std::string snapshot;
  bool view = false;
  bool free_run = false;
  int realtime_priority = 85;  // above robot_server's WBC (80) and far above its MPC (normal)
  bool dds = false;
  SecurityCli security;
  DdsNetworkCli network;
  int domain = 0;
  std::string robot_name;
  double command_timeout_s = 0.1;
  std::string log_level = "info";
};

/// The robot of --urdf and its profile, what was inferred printed.
RobotSetup loadRobot(const Options& options) {
  const std::string profile_path =
      options.profile.empty() ? defaultProfilePath(options.urdf) : options.profile;
  RobotProfile profile = loadRobotProfile(options.urdf, profile_path);
  logRobotProfile("sim_robot", profile);
  if (!options.base.empty() && options.base != (profile.floating() ? "floating" : "fixed")) {
    throw std::invalid_argument("--base " + options.base + " contradicts the profile's base (" +
                                (profile.floating() ? "floating" : "fixed") + ")");
  }
  return RobotSetup(std::move(profile));
}

SimSettings loadSettings(const Options& options, bool config_given,
                         const std::optional<RobotSetup>& robot) {
  SimSettings settings;
  if (config_given || std::filesystem::exists(options.config)) {
    settings = loadSimSettings(options.config);
  } else {
    spdlog::info("sim_robot: no {} here; using the built-in scene", options.config);
  }
  if (robot) useRobotSetup(settings, *robot);
  if (options.base == "fixed") {
    settings.base_type = BaseType::kFixed;
  } else if (options.base == "floating") {
    settings.base_type = BaseType::kFloating;
  }
  if (options.rate_hz > 0.0) settings.rate_hz = options.rate_hz;
  validateSimSettings(settings);
  return settings;
}

/// Step compute times of one report interval, in a buffer reserved up front.
class StepTimes {
 public:
  explicit StepTimes(std::size_t capacity) { samples_.reserve(capacity); }
  void add(TimeNs t) {
    if (samples_.size() < samples_.capacity()) samples_.push_back(t);
    max_ = std::max(max_, t);
  }
  double medianUs() {
    if (samples_.empty()) return 0.0;
    auto middle = samples_.begin() + static_cast<std::ptrdiff_t>(samples_.size() / 2);
    std::nth_element(samples_.begin(), middle, samples_.end());
    return static_cast<double>(*middle) * 1e-3;
  }
  double maxUs() const { return static_cast<double>(max_) * 1e-3; }
  void clear() {
    samples_.clear();
    max_ = 0;
  }

 private:
  std::vector<TimeNs> samples_;
  TimeNs max_ = 0;
};

int run(const Options& options, bool config_given) {
  if (!options.dds && !options.network.request.empty()) {
    throw std::invalid_argument("--interface and --peer apply to --dds");
  }
  if (!options.profile.empty() && options.urdf.empty()) {
    throw std::invalid_argument("--profile applies to --urdf");
  }
  std::optional<RobotSetup> robot;
  if (!options.urdf.empty()) robot = loadRobot(options);
  const SimSettings settings = loadSettings(options, config_given, robot);
  SteadyClock clock;
  SimWorld world(settings);
  const RobotModel model =
      robot ? robot->model() : RobotModel::fromUrdf(settings.urdf_path, settings.base_type);
  checkWireJointOrder(world, model);
  Eigen::VectorXd effort(world.numJoints());
  for (int j = 0; j < world.numJoints(); ++j) effort(j) = world.robot().joints[j].effort;
  HoldController hold(model, world.jointNames(), effort, settings.foot_links, settings.hold,
                      settings.timeStep());
  if (!settings.start) world.reset(hold.nominalJointPosition(), hold.nominalBasePose());
  warnIfDropped(world);
  spdlog::info("sim_robot: {} ({} joints, {:.2f} kg, {} base) at {:.0f} Hz, {} solver iterations{}",
               world.robot().name, world.numJoints(), world.totalMass(),
               settings.base_type == BaseType::kFloating ? "floating" : "fixed", settings.rate_hz,
               settings.solver_iterations, options.hold ? ", holding the nominal pose" : "");
  std::unique_ptr<DdsRobotInterface> dds;
  if (options.dds) {
    options.network.apply("sim_robot", settings.network);
    const std::string robot = options.robot_name.empty() ? world.robot().name : options.robot_name;
    const SecurityOptions security = options.security.options("sim_robot");
    if (security.enabled) checkSecurityFiles(security);
    dds = std::make_unique<DdsRobotInterface>(options.domain, robot, world.jointNames(),
                                              world.robot().name, clock, security);
    spdlog::info(
        "sim_robot: DDS domain {}: publishing {} every {} step(s) and the joint names on {}, "
        "commands from {}",
        options.domain, dds->stateTopic(), settings.publish_decimation, dds->jointsTopic(),
        dds->commandTopic());
  }
  const char* fallback =
      options.hold ? "the hold controller, frozen at the measured posture" : "zero torques";
  if (!options.dds && !options.hold) {
    spdlog::warn("sim_robot: neither --hold nor --dds: the joints get zero torques");
  }

  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(world.numJoints());
  const Eigen::Vector3d base_start = world.state().base_pose_world.translation;
  const TimeNs period = secondsToNs(settings.timeStep());
  const std::uint64_t max_steps =
      options.duration_s > 0.0
          ? static_cast<std::uint64_t>(options.duration_s * settings.rate_hz + 0.5)
          : UINT64_MAX;
  StepTimes step_times(static_cast<std::size_t>(settings.rate_hz * settings.report_interval_s * 2));
  const TimeNs report_every = secondsToNs(settings.report_interval_s);
  const TimeNs start = clock.now();
  TimeNs last_report = start;
  double last_report_sim = 0.0;

  // Catch up at most 50 ms after a late wake-up; beyond that, drop the missed deadlines.
  RealtimePacer pacer(clock, period, std::max(1, static_cast<int>(0.05 * settings.rate_hz)));
  std::uint64_t last_late = 0, last_dropped = 0;
  Eigen::VectorXd commanded = zero;
  bool commands_active = false;
  bool in_fallback = false;
  const TimeNs command_timeout = secondsToNs(options.command_timeout_s);
  TimeNs next_view = start;
  if (options.view) {
    if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
      throw std::invalid_argument(
          "--view needs a display (DISPLAY is not set); use --snapshot FILE.png");
    }
    cv::namedWindow("tether sim_robot", cv::WINDOW_AUTOSIZE);
  }
  const auto step = [&]() {
    const TimeNs t0 = clock.now();
    const bool have_command = dds && dds->poll(command_timeout);
    if (have_command != commands_active && dds) {
      if (have_command) {
        spdlog::info("sim_robot: joint commands arriving on {}", dds->commandTopic());
      } else {
        spdlog::warn("sim_robot: no valid joint command for {:.0f} ms: applying {}",
                     options.command_timeout_s * 1e3, fallback);
      }
      commands_active = have_command;
    }
    if (have_command) {
      dds->commandTorque(world.measurement(), commanded);
      world.step(commanded);
    } else {
      // The fallback engages (at start or when commands stop): it holds what it measures now.
      if (!in_fallback) hold.freeze(world.measurement());
      world.step(options.hold ? hold.torque(world.measurement()) : zero);
    }
    in_fallback = !have_command;
    if (dds && world.state().step % static_cast<std::uint64_t>(settings.publish_decimation) == 0) {
      dds->publish(world.measurement());
    }
    const TimeNs t1 = clock.now();
    step_times.add(t1 - t0);
    if (t1 - last_report >= report_every) {
      const double sim = world.state().time_s;
      const double wall = nsToSeconds(t1 - last_report);
      const PacerStats& stats = pacer.stats();
      spdlog::info(
          "sim_robot: t = {:.1f} s, real-time factor {:.3f}, late steps {}, dropped {}, step "
          "median {:.0f} us max {:.0f} us, base drift {:.4f} m",
          sim, (sim - last_report_sim) / wall, stats.late - last_late, stats.dropped - last_dropped,
          step_times.medianUs(), step_times.maxUs(),
          (world.state().base_pose_world.translation - base_start).norm());
      last_report = t1;
      last_report_sim = sim;
      last_late = stats.late;
      last_dropped = stats.dropped;
      step_times.clear();
    }
    if (options.view && t1 >= next_view) {
      // The window refreshes at about 30 Hz of wall time; the pacer absorbs the drawing time.
      const std::string caption =
          fmt::format("{}  t = {:.2f} s", world.robot().name, world.state().time_s);
      cv::imshow("tether sim_robot", renderOrthographicViews(world.sceneShapes(), {}, caption));
      cv::pollKey();
      next_view = t1 + 33'000'000;
    }
    return !g_stop.load() && world.state().step < max_steps;
  };
  if (options.free_run) {
    while (step()) {
    }
  } else {
    const bool fifo = options.realtime_priority > 0 &&
                      requestRealtimeScheduling(options.realtime_priority, "sim_robot physics");
    // A SCHED_FIFO physics thread that cannot keep up pauses a step now and then.
    CatchUpBrake brake(clock, std::max(1, static_cast<int>(0.05 * settings.rate_hz)), 5 * period);
    std::uint64_t late_seen = 0;
    pacer.run([&] {
      const bool go_on = step();
      const std::uint64_t late = pacer.stats().late;
      if (fifo) brake.afterStep(late != late_seen);
      late_seen = late;
      return go_on;
    });
  }
  const double wall = nsToSeconds(clock.now() - start);
  const double sim = world.state().time_s;
  spdlog::info(
      "sim_robot: simulated {:.3f} s in {:.3f} s: real-time factor {:.3f}, {} late steps, {} "
      "dropped, base drift {:.4f} m",
      sim, wall, wall > 0.0 ? sim / wall : 0.0, pacer.stats().late, pacer.stats().dropped,
      (world.state().base_pose_world.translation - base_start).norm());
  if (dds) {
    spdlog::info("sim_robot: published {} states; commands accepted {}, rejected {}, wrong size {}",
                 dds->published(), dds->commandsAccepted(), dds->commandsRejected(),
                 dds->wrongJointCount());
  }
  if (!options.snapshot.empty()) {
    saveSnapshot(world, options.snapshot);
    spdlog::info("sim_robot: snapshot written to {}", options.snapshot);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sim_robot: Bullet simulation of the robot and its surroundings, real-time paced"};
  Options options;
  app.add_option("--config", options.config, "scene and physics YAML")->capture_default_str();
  app.add_option("--urdf", options.urdf,
                 "robot description, with its profile (replaces the config's robot section)");
  app.add_option("--profile", options.profile,
                 "robot profile of --urdf (default: <urdf stem>.profile.yaml next to it, else "
                 "inferred)");
  app.add_option("--base", options.base, "floating or fixed (overrides robot.base)")
      ->check(CLI::IsMember({"floating", "fixed"}));
  app.add_option("--rate", options.rate_hz, "physics rate in Hz (overrides physics.rate_hz)")
      ->check(CLI::Range(100.0, 4000.0));
  app.add_flag("--hold", options.hold, "keep the robot at its nominal pose (PD + gravity comp.)");
  app.add_option("--duration", options.duration_s, "stop after this simulated time (s); 0 = run")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--view", options.view,
               "show the side, front and top views in a window (needs a display)");
  app.add_option("--snapshot", options.snapshot,
                 "write orthographic views of the last frame (PNG)");
  app.add_flag("--free-run", options.free_run, "step as fast as possible instead of real time");
  app.add_option("--rt-priority", options.realtime_priority,
                 "SCHED_FIFO priority of the physics, 0 = normal (not permitted: nice -10)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  app.add_flag("--dds", options.dds,
               "publish tether/<robot>/state and apply tether/<robot>/command (DDS)");
  app.add_option("--domain", options.domain, "DDS domain id")->check(CLI::Range(0, 232));
  addSecurityOptions(app, options.security);
  addDdsNetworkOptions(app, options.network);
  app.add_option("--robot-name", options.robot_name, "<robot> in the topic names (URDF name)");
  app.add_option("--command-timeout", options.command_timeout_s,
                 "s without a valid command before falling back to --hold or zero torques")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--log-level", options.log_level, logLevelNames())->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const bool config_given = app.count("--config") > 0;
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    setLogLevel(options.log_level);
    return run(options, config_given);
  } catch (const ConfigError& e) {
    spdlog::error("sim_robot: config {}", e.what());
    return 2;
  } catch (const ProfileError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    spdlog::error("sim_robot: {}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("sim_robot: {}", e.what());
    return 1;
  }
}
