// robot_server: the robot-side daemon. Hosts the MPC thread and the whole-body controller, applies
// each received operator target through the policy's K_aug at the WBC rate, drives the robot (the
// simulator in this process, or over DDS sim_robot or a hardware driver speaking the same
// topics), streams the wrench back and publishes its status. SIGINT/SIGTERM: the robot is put on
// hold first, then everything stops. Lines on standard input are the robot-side operator's
// console: `grant <operator_id>` hands control to an operator that has asked for it, `revoke`
// takes it away, `status` prints one line.
//
//   robot_server                                   # deploy/robot.yaml, in-process simulator
//   robot_server --sim dds --mode augmented        # against `sim_robot --dds`
//   robot_server --robot arm_fixed_base --duration 20 --record out/robot.csv

#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "common/clock.hpp"
#include "common/config.hpp"
#include "common/csv_recorder.hpp"
#include "common/deploy_files.hpp"
#include "common/log.hpp"
#include "common/rate_loop.hpp"
#include "protocol/impairment_cli.hpp"
#include "protocol/security.hpp"
#include "protocol/security_cli.hpp"
#include "robot_server/server/dds_robot_client.hpp"
#include "robot_server/server/dds_server_link.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/server/teleop_server.hpp"
#include "sim_robot/inprocess_robot.hpp"
#include "sim_robot/sim_config.hpp"

namespace tether {
namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop.store(true);
}

struct Options {
  std::string config = deployFile("robot.yaml");
  std::string mode;
  std::string robot;
  std::string sim;
  std::string robot_name;
  int domain = -1;
  double duration_s = 0.0;  // 0: until a signal
  double hold_on_exit_s = 0.5;
  std::string record;
  std::string log_level = "info";
  ImpairmentOptions impair;
  SecurityCli security;
};

/// One console line; false once standard input is closed.
bool pollConsole(DdsServerLink& link, TeleopServer& server, SteadyClock& clock) {
  pollfd fd{STDIN_FILENO, POLLIN, 0};
  if (poll(&fd, 1, 0) <= 0) return true;
  if ((fd.revents & (POLLIN | POLLHUP)) == 0) return true;
  char buffer[256];
  const ssize_t n = read(STDIN_FILENO, buffer, sizeof(buffer) - 1);
  if (n <= 0) return false;
  buffer[n] = '\0';
  std::string line(buffer);
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.pop_back();
  }
  if (line.rfind("grant ", 0) == 0) {
    const std::string who = line.substr(6);
    if (link.control().grantTo(who)) {
      spdlog::info("robot_server: control granted to '{}' by the robot's operator", who);
    } else {
      spdlog::warn("robot_server: cannot grant control to '{}': it has not asked for it", who);
    }
  } else if (line == "revoke") {
    link.control().authority().revoke(clock.now());
    spdlog::info("robot_server: control revoked by the robot's operator");
  } else if (line == "status") {
    const TickRecord& t = server.statusTick();
    const ControlState c = link.control().authority().state();
    spdlog::info("robot_server: {} | control {} | ee [{:.3f} {:.3f} {:.3f}]",
                 serverModeName(server.mode()), c.held ? "held by '" + c.holder + "'" : "free",
                 t.ee_position.x(), t.ee_position.y(), t.ee_position.z());
  } else if (!line.empty()) {
    spdlog::warn(
        "robot_server: console: unknown command '{}' (grant <operator_id>, revoke, status)", line);
  }
  return true;
}

std::string existingPath(const std::string& path) {
  return std::filesystem::exists(path) ? path : resolveProjectPath(path);
}

SimSettings inProcessSimSettings(const ServerSettings& s) {
  SimSettings sim = loadSimSettings(existingPath(s.sim_config));
  if (s.baseType() == BaseType::kFixed) useFixedBaseRobot(sim, resolveProjectPath(s.urdf()));
  return sim;
}

std::vector<std::string> recorderColumns() {
  return {"t_s",          "mode",        "x_d_x",         "x_d_y",     "x_d_z",
          "v_d_x",        "v_d_y",       "v_d_z",         "ee_x",      "ee_y",
          "ee_z",         "ee_ref_x",    "ee_ref_y",      "ee_ref_z",  "base_x",
          "base_y",       "base_z",      "force_x",       "force_y",   "force_z",
          "policy_age_s", "tick_time_s", "policy_time_s", "qp_time_s", "applied_seq"};
}

void record(CsvRecorder& recorder, const TickRecord& r) {
  const double row[] = {r.t,
                        static_cast<double>(r.mode),
                        r.x_d.x(),
                        r.x_d.y(),
                        r.x_d.z(),
                        r.v_d.x(),
                        r.v_d.y(),
                        r.v_d.z(),
                        r.ee_position.x(),
                        r.ee_position.y(),
                        r.ee_position.z(),
                        r.ee_reference.x(),
                        r.ee_reference.y(),
                        r.ee_reference.z(),
                        r.base_position.x(),
                        r.base_position.y(),
                        r.base_position.z(),
                        r.contact_force.x(),
                        r.contact_force.y(),
                        r.contact_force.z(),
                        r.policy_age,
                        r.tick_time,
                        r.policy_time,
                        r.qp_time,
                        static_cast<double>(r.applied_target_seq)};
  recorder.record(row);
}

int run(const Options& o) {
  setLogLevel(o.log_level);
  ServerSettings settings = loadServerSettings(o.config);
  if (!o.mode.empty()) settings.teleop.mpc.mode = parseControllerMode(o.mode);
  if (!o.robot.empty()) settings.robot = parseRobotKind(o.robot);
  if (!o.sim.empty()) settings.sim = parseRobotLink(o.sim);
  if (!o.robot_name.empty()) settings.robot_name = o.robot_name;
  if (o.domain >= 0) settings.domain = o.domain;
  const SecurityOptions security = o.security.options("robot_server", settings.security);
  if (security.enabled) checkSecurityFiles(security);
  const LinkImpairment impairment = o.impair.parse();

  SteadyClock clock;
  ServerLinkOptions link_options;
  link_options.domain = settings.domain;
  link_options.robot = settings.robot_name;
  link_options.impairment = impairment;
  link_options.security = security;
  DdsServerLink link(clock, link_options);

  std::unique_ptr<InProcessRobot> sim;
  std::unique_ptr<DdsRobotClient> dds_robot;
  RobotInterface* robot = nullptr;
  if (settings.sim == RobotLink::kInProcess) {
    sim = std::make_unique<InProcessRobot>(inProcessSimSettings(settings), clock);
    robot = sim.get();
  } else {
    const RobotModel model =
        RobotModel::fromUrdf(resolveProjectPath(settings.urdf()), settings.baseType());
    dds_robot = std::make_unique<DdsRobotClient>(link.participant(), settings.robot_name,
                                                 static_cast<int>(model.joint_names.size()), clock);
    robot = dds_robot.get();
  }
  TeleopServer server(settings, *robot, clock, MpcMode::kRealTime);
  link.attach(server);

  std::unique_ptr<CsvRecorder> recorder;
  if (!o.record.empty()) {
    const auto parent = std::filesystem::path(o.record).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    recorder = std::make_unique<CsvRecorder>(o.record, recorderColumns());
  }

  spdlog::info("robot_server: robot via {}, operators via {}", robot->describe(), link.describe());
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  if (sim) sim->start();
  server.start();

  // The WBC on its own thread at its rate; the status, control and reports on this one.
  std::atomic<bool> wbc_stop{false};
  RateLoop* wbc_ptr = nullptr;
  RateLoop wbc(clock, {.name = "wbc", .period = server.tickPeriod(), .realtime_priority = 80},
               [&](TimeNs) {
                 server.tick();
                 link.publishWrench(server.wrench());
                 if (recorder) record(*recorder, server.lastTick());
                 if (wbc_stop.load(std::memory_order_relaxed)) wbc_ptr->stop();
               });
  wbc_ptr = &wbc;
  std::thread wbc_thread([&] { wbc.run(); });

  const TimeNs start = clock.now();
  const TimeNs status_period = secondsToNs(1.0 / settings.status_rate_hz);
  TimeNs next_status = start, next_report = start + kNsPerSecond * 5;
  std::uint64_t published_at_report = 0;
  bool console = true;
  while (!g_stop.load() &&
         (o.duration_s <= 0.0 || clock.now() - start < secondsToNs(o.duration_s))) {
    clock.sleepUntil(next_status);
    next_status += status_period;
    link.pollStatus();
    if (console) console = pollConsole(link, server, clock);
    if (clock.now() >= next_report) {
      next_report += kNsPerSecond * 5;
      const TickRecord& t = server.statusTick();
      const ServerCounters c = server.counters();
      const std::uint64_t published = server.mpc() ? server.mpc()->numPublished() : 0;
      const double mpc_rate = static_cast<double>(published - published_at_report) / 5.0;
      published_at_report = published;
      spdlog::info(
          "robot_server: {} | ee [{:.3f} {:.3f} {:.3f}] x_d [{:.3f} {:.3f} {:.3f}] | policy age "
          "{:.1f} ms | mpc {:.1f} Hz, {} failures | targets {} accepted, {} rejected, {} from "
          "others",
          serverModeName(server.mode()), t.ee_position.x(), t.ee_position.y(), t.ee_position.z(),
          t.x_d.x(), t.x_d.y(), t.x_d.z(), t.policy_age * 1e3, mpc_rate,
          server.mpc() ? server.mpc()->numFailures() : 0, c.targets_accepted,
          server.targetRejects().total(), link.targetsFromOthers());
    }
  }

  // Shut down: the robot on hold first, for a moment, then the threads stop.
  spdlog::info("robot_server: stopping: the robot holds for {:.1f} s first", o.hold_on_exit_s);
  server.requestShutdownHold();
  const TimeNs hold_until = clock.now() + secondsToNs(o.hold_on_exit_s);
  while (clock.now() < hold_until) {
    clock.sleepUntil(std::min(hold_until, clock.now() + status_period));
    link.pollStatus();
  }
  wbc_stop.store(true);
  wbc_thread.join();
  server.stop();
  if (sim) sim->stop();
  if (recorder) recorder->close();

  const ServerCounters c = server.counters();
  const DurationStats period = wbc.periodStats();
  std::printf("robot_server: %s, %.1f s\n", serverModeName(server.mode()),
              nsToSeconds(clock.now() - start));
  std::printf("  wbc           %llu ticks, period median %.1f us, p99 %.1f us, %llu overruns\n",
              static_cast<unsigned long long>(c.ticks), period.median_s * 1e6, period.p99_s * 1e6,
              static_cast<unsigned long long>(wbc.overruns()));
  if (server.mpc()) {
    std::printf("  mpc           %llu calls, %llu published, %llu failures\n",
                static_cast<unsigned long long>(server.mpc()->numCalls()),
                static_cast<unsigned long long>(server.mpc()->numPublished()),
                static_cast<unsigned long long>(server.mpc()->numFailures()));
  }
  std::printf("  targets       %llu accepted, %llu rejected, %llu from others, %llu clamped\n",
              static_cast<unsigned long long>(c.targets_accepted),
              static_cast<unsigned long long>(server.targetRejects().total()),
              static_cast<unsigned long long>(link.targetsFromOthers()),
              static_cast<unsigned long long>(c.targets_clamped));
  std::printf(
      "  safety        %llu holds, %llu posture holds, %llu dampings, %llu qp fallbacks\n",
      static_cast<unsigned long long>(c.holds), static_cast<unsigned long long>(c.posture_holds),
      static_cast<unsigned long long>(c.dampings), static_cast<unsigned long long>(c.qp_failures));
  std::printf("  shutdown      robot on hold: %s\n",
              server.lastTick().hold_reason == HoldReason::kShutdown ? "yes" : "no");  // joined
  return 0;
}

}  // namespace
}  // namespace tether

int main(int argc, char** argv) {
  tether::Options o;
  CLI::App app{"robot_server: MPC + whole-body controller daemon of Tether"};
  app.add_option("--config", o.config, "robot_server settings (YAML)")->capture_default_str();
  app.add_option("--mode", o.mode,
                 "controller mode: baseline, feedforward, augmented, full_feedback, oracle");
  app.add_option("--robot", o.robot, "quadruped_manipulator or arm_fixed_base");
  app.add_option("--sim", o.sim, "robot interface: inprocess or dds");
  app.add_option("--robot-name", o.robot_name, "DDS topics tether/<name>/...");
  app.add_option("--domain", o.domain, "DDS domain")->check(CLI::Range(0, 230));
  app.add_option("--duration", o.duration_s, "seconds to run (0: until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--hold-on-exit", o.hold_on_exit_s, "seconds on hold before stopping")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--record", o.record, "CSV of every WBC tick");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  tether::addImpairmentOptions(app, o.impair, false);
  tether::addSecurityOptions(app, o.security);
  CLI11_PARSE(app, argc, argv);
  try {
    return tether::run(o);
  } catch (const tether::SecurityError& e) {
    std::fprintf(stderr, "robot_server: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robot_server: %s\n", e.what());
    return 1;
  }
}
