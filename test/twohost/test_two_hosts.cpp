// Two computers emulated by network namespaces (test/util/two_hosts): the harness itself, DDS
// discovery across the veth pair by unicast (--peer) and by multicast (--interface alone), and the
// teleoperation end to end: sim_robot and robot_server in namespace "robot", operator_station in
// "operator" with its own CLOCK_MONOTONIC (a time namespace), each with --interface and --peer;
// clocks an hour apart and 5 s apart, a new operator on a clock 0.5 s later, the path cut for 2 s,
// the server restarted, DDS Security. Needs root (skips otherwise). DDS domain 0: the namespaces
// isolate it from every other test.
#include <gtest/gtest.h>

#include <time.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "protocol/dds_config.hpp"
#include "test/protocol/pki_util.hpp"
#include "test/util/text_match.hpp"
#include "test/util/two_hosts.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

using test::HostProcess;
using test::TwoHosts;

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string outDir(const std::string& name) {
  const std::string dir = std::string(TETHER_SOURCE_DIR) + "/build/test-output-twohost/" + name;
  std::filesystem::create_directories(dir);
  return dir;
}

/// Children must use their --interface/--peer: a CYCLONEDDS_URI in the test's environment would
/// win.
void clearCycloneUri() {
  unsetenv("CYCLONEDDS_URI");
}

#define SKIP_WITHOUT_NAMESPACES()                                                                 \
  do {                                                                                            \
    if (const std::string why = TwoHosts::unavailableReason(); !why.empty()) GTEST_SKIP() << why; \
  } while (false)

/// Waits until pattern appears in the process's log; false when it exits or the time is up.
bool waitForLog(HostProcess& p, const std::string& pattern, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (readText(p.log()).find(pattern) != std::string::npos) return true;
    if (!p.running()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

bool netnsExists(const std::string& name) {
  return std::filesystem::exists("/run/netns/" + name);
}

TEST(TwoHostsHarness, MakesTwoLinkedHostsAndRemovesThem) {
  SKIP_WITHOUT_NAMESPACES();
  std::string robot_ns, operator_ns;
  {
    TwoHosts hosts;
    robot_ns = hosts.robot().netns;
    operator_ns = hosts.op().netns;
    EXPECT_TRUE(netnsExists(robot_ns));
    EXPECT_TRUE(netnsExists(operator_ns));
    EXPECT_NE(hosts.robot().address, hosts.op().address);
    // Each end has its address and lo up; the other end's address is reachable only via the veth.
    EXPECT_EQ(hosts.run(hosts.robot(), "ip -4 addr show dev " + hosts.robot().interface +
                                           " | grep -q " + hosts.robot().address),
              0);
    EXPECT_EQ(hosts.run(hosts.op(), "ip link show dev lo | grep -q UP"), 0);
    hosts.cutLink();
    EXPECT_EQ(hosts.run(hosts.op(),
                        "ip link show dev " + hosts.op().interface + " | grep -q \"state DOWN\""),
              0);
    hosts.restoreLink();
    EXPECT_EQ(hosts.run(hosts.op(), "ip link show dev " + hosts.op().interface + " | grep -q UP"),
              0);
    // A time namespace: CLOCK_MONOTONIC an hour ahead of this process's.
    const std::string log = outDir("harness") + "/clock.log";
    HostProcess clock = hosts.spawn(hosts.op(), {"cat", "/proc/self/timens_offsets"}, log, 3600);
    EXPECT_EQ(clock.wait(10.0), 0);
    EXPECT_NE(readText(log).find("monotonic        3600"), std::string::npos) << readText(log);
  }
  EXPECT_FALSE(netnsExists(robot_ns)) << "removed by the destructor";
  EXPECT_FALSE(netnsExists(operator_ns));
}

/// tether_protocol_peer echo in the robot's namespace and send in the operator's, each with the
/// Cyclone configuration of network; send exits 0 once its writer matched the echo's reader.
int peersMatch(const TwoHosts& hosts, const DdsNetwork& robot_net, const DdsNetwork& op_net,
               const std::string& name, int discovery_timeout_s = 20) {
  const std::string dir = outDir(name);
  HostProcess echo = hosts.spawn(hosts.robot(),
                                 {"env", "CYCLONEDDS_URI=" + ddsConfigXml(robot_net),
                                  TETHER_PEER_EXE, "echo", "--domain", "0", "--seconds", "30"},
                                 dir + "/echo.log");
  HostProcess send = hosts.spawn(hosts.op(),
                                 {"env", "CYCLONEDDS_URI=" + ddsConfigXml(op_net), TETHER_PEER_EXE,
                                  "send", "--domain", "0", "--seconds", "1", "--pause", "0",
                                  "--discovery-timeout", std::to_string(discovery_timeout_s)},
                                 dir + "/send.log");
  const int code = send.wait(40.0);
  echo.terminate();
  echo.wait(10.0);
  return code;
}

TEST(TwoHostsDds, PeersDiscoverEachOtherByUnicastAndByMulticast) {
  SKIP_WITHOUT_NAMESPACES();
  TwoHosts hosts;
  const DdsNetwork robot_unicast{hosts.robot().interface, {hosts.op().address}};
  const DdsNetwork op_unicast{hosts.op().interface, {hosts.robot().address}};
  EXPECT_EQ(peersMatch(hosts, robot_unicast, op_unicast, "unicast"), 0)
      << readText(outDir("unicast") + "/send.log");
  const DdsNetwork robot_multicast{hosts.robot().interface, {"localhost"}};
  const DdsNetwork op_multicast{hosts.op().interface, {"localhost"}};
  ASSERT_EQ(ddsDiscovery(op_multicast), DdsDiscovery::kMulticast);
  EXPECT_EQ(peersMatch(hosts, robot_multicast, op_multicast, "multicast"), 0)
      << readText(outDir("multicast") + "/send.log");
  // And the loopback default does not reach the other host.
  EXPECT_NE(peersMatch(hosts, DdsNetwork{}, DdsNetwork{}, "loopback", 5), 0);
}

/// One teleoperation run across the link: what runs where.
struct TeleopRun {
  std::string name;
  double operator_offset_s = 0.0;      // the operator computer's CLOCK_MONOTONIC - the robot's
  bool arm = false;                    // arm_fixed_base instead of the quadruped
  const test::TempPki* pki = nullptr;  // DDS Security on every participant
};

/// The figures of a robot_server run (its report and tick CSV) and the operator station's.
struct TeleopFigures {
  long targets_sent = 0;       // operator_station summary
  long wrenches_received = 0;  // operator_station summary
  long targets_accepted = 0;   // robot_server report
  long targets_rejected = 0;
  long targets_applied = 0;  // distinct applied_seq in robot_server's tick CSV
  std::size_t following_ticks = 0;
  double tracking_median_m = NAN;  // |ee - x_d| over the ticks following the operator
  double tracking_p90_m = NAN;
  double operator_estimate_s = NAN;  // the operator's estimate of the robot's clock - its own
  double robot_estimate_s = NAN;     // the robot's estimate of the operator's clock - its own
  std::string operator_log, server_log;
};

/// The number in the first group of pattern's last match in text (a final report follows the
/// periodic lines); -1 when none. Patterns: POSIX extended syntax (test/util/text_match.hpp).
long lastNumber(const std::string& text, const std::string& pattern) {
  const std::vector<std::string> found = test::firstGroups(text, pattern);
  return found.empty() ? -1 : std::stol(found.back());
}

double lastDecimal(const std::string& text, const std::string& pattern) {
  const std::vector<std::string> found = test::firstGroups(text, pattern);
  return found.empty() ? NAN : std::strtod(found.back().c_str(), nullptr);
}

/// One row of robot_server's tick CSV (--record): what the tests read.
struct TickRow {
  double t_s = 0.0;  // the robot's CLOCK_MONOTONIC: this process's too
  int mode = 0;      // 0 running (following), 1 hold, ...
  long applied_seq = 0;
  double error_m = 0.0;  // |ee - x_d|
};

std::vector<TickRow> readTickCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) names.push_back(name);
  }
  auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t t = column("t_s"), mode = column("mode"), seq = column("applied_seq");
  const std::size_t ee[3] = {column("ee_x"), column("ee_y"), column("ee_z")};
  const std::size_t xd[3] = {column("x_d_x"), column("x_d_y"), column("x_d_z")};
  std::vector<TickRow> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
    if (v.size() != names.size()) continue;  // a torn last row
    TickRow r;
    r.t_s = v[t];
    r.mode = static_cast<int>(v[mode]);
    r.applied_seq = static_cast<long>(v[seq]);
    double e2 = 0.0;
    for (int a = 0; a < 3; ++a) e2 += (v[ee[a]] - v[xd[a]]) * (v[ee[a]] - v[xd[a]]);
    r.error_m = std::sqrt(e2);
    rows.push_back(r);
  }
  return rows;
}

/// Following ticks, their tracking and the distinct targets applied, from the tick CSV.
void addTicks(const std::vector<TickRow>& rows, TeleopFigures& f) {
  std::vector<double> errors;
  std::set<long> applied;
  for (const TickRow& r : rows) {
    if (r.applied_seq > 0) applied.insert(r.applied_seq);
    if (r.mode == 0) errors.push_back(r.error_m);
  }
  f.targets_applied = static_cast<long>(applied.size());
  f.following_ticks = errors.size();
  if (errors.empty()) return;
  std::sort(errors.begin(), errors.end());
  f.tracking_median_m = errors[errors.size() / 2];
  f.tracking_p90_m = errors[errors.size() * 9 / 10];
}

double monotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The processes of one run: sim_robot and robot_server on the robot's host, operator_station on
/// the operator's, each with --interface/--peer towards the other host.
class TeleopSession {
 public:
  explicit TeleopSession(TeleopRun run) : run_(std::move(run)), dir_(outDir(run_.name)) {
    clearCycloneUri();
  }

  std::vector<std::string> robotArgs(std::vector<std::string> argv) const {
    for (const std::string& a : {std::string("--interface"), hosts_.robot().interface,
                                 std::string("--peer"), hosts_.op().address}) {
      argv.push_back(a);
    }
    if (run_.pki != nullptr) {
      for (const std::string& a : {std::string("--secure"), std::string("--pki"), run_.pki->dir()})
        argv.push_back(a);
    }
    return argv;
  }

  void startSim() {
    std::vector<std::string> argv{TETHER_SIM_ROBOT_EXE, "--dds", "--robot-name", "sim", "--hold"};
    if (run_.arm) {
      for (const char* a :
           {"--urdf", TETHER_SOURCE_DIR "/deploy/robots/arm_fixed_base.urdf", "--base", "fixed"})
        argv.push_back(a);
    }
    sim_.emplace(hosts_.spawn(hosts_.robot(), robotArgs(argv), dir_ + "/sim_robot.log"));
    ASSERT_TRUE(waitForLog(*sim_, "publishing tether/sim/state", 30.0)) << readText(sim_->log());
  }

  /// robot_server number n (1, 2 after a restart), recording its ticks to robot<n>.csv.
  void startServer(int n) {
    const std::string csv = csvPath(n);
    std::filesystem::remove(csv);
    std::vector<std::string> argv{
        TETHER_ROBOT_SERVER_EXE, "--sim", "dds", "--robot-name", "sim", "--record", csv,
        "--hold-on-exit",        "0.3"};
    if (run_.arm) {
      argv.push_back("--robot");
      argv.push_back("arm_fixed_base");
    }
    server_.emplace(hosts_.spawn(hosts_.robot(), robotArgs(argv),
                                 dir_ + "/robot_server" + std::to_string(n) + ".log"));
    // sim_robot and robot_server share the robot's host: they find each other through localhost.
    ASSERT_TRUE(waitForLog(*server_, "the MPC's policy is back", 60.0)) << readText(server_->log());
  }

  /// Stops the running robot_server (SIGTERM: it holds the robot first); its log.
  std::string stopServer() {
    server_->terminate();
    EXPECT_EQ(server_->wait(20.0), 0) << readText(server_->log());
    const std::string log = readText(server_->log());
    server_.reset();
    return log;
  }

  /// operator_station number n: a circle for duration_s, its clock offset_s from the robot's.
  void startOperator(int n, double duration_s, double offset_s) {
    std::vector<std::string> argv{TETHER_OPERATOR_STATION_EXE,
                                  "--link",
                                  "dds",
                                  "--robot",
                                  "sim",
                                  "--device",
                                  "sim",
                                  "--motion",
                                  "circle",
                                  "--duration",
                                  std::to_string(duration_s),
                                  "--interface",
                                  hosts_.op().interface,
                                  "--peer",
                                  hosts_.robot().address};
    if (run_.pki != nullptr) {
      for (const std::string& a : {std::string("--secure"), std::string("--pki"), run_.pki->dir()})
        argv.push_back(a);
    }
    op_.emplace(hosts_.spawn(hosts_.op(), argv,
                             dir_ + "/operator_station" + std::to_string(n) + ".log", offset_s));
  }
  /// Until the operator station has an estimate of the robot's clock.
  bool waitForSync(double timeout_s = 30.0) {
    return waitForLog(*op_, "clock of the robot synchronised", timeout_s);
  }
  /// Waits for the operator station's end; its log.
  std::string finishOperator(double timeout_s = 90.0) {
    EXPECT_EQ(op_->wait(timeout_s), 0) << readText(op_->log());
    const std::string log = readText(op_->log());
    op_.reset();
    return log;
  }

  void stopSim() {
    sim_->terminate();
    EXPECT_EQ(sim_->wait(20.0), 0) << readText(sim_->log());
    sim_.reset();
  }

  std::string csvPath(int n) const { return dir_ + "/robot" + std::to_string(n) + ".csv"; }
  TwoHosts& hosts() { return hosts_; }
  const TeleopRun& run() const { return run_; }

 private:
  TeleopRun run_;
  std::string dir_;
  TwoHosts hosts_;
  std::optional<HostProcess> sim_, server_, op_;
};

TeleopFigures figures(const std::string& operator_log, const std::string& server_log,
                      const std::vector<TickRow>& ticks) {
  TeleopFigures f;
  f.operator_log = operator_log;
  f.server_log = server_log;
  f.targets_sent = lastNumber(operator_log, "packets +([0-9]+) targets sent");
  f.wrenches_received = lastNumber(operator_log, "([0-9]+) wrenches received");
  f.targets_accepted = lastNumber(server_log, "\n  targets +([0-9]+) accepted");
  f.targets_rejected = lastNumber(server_log, "\n  targets +[0-9]+ accepted, ([0-9]+) rejected");
  f.operator_estimate_s = lastDecimal(operator_log, "clock offset ([-+]?[0-9.]+) s");
  f.robot_estimate_s = lastDecimal(server_log, "clock +operator offset ([-+]?[0-9.]+) s");
  addTicks(ticks, f);
  return f;
}

void print(const char* what, const TeleopFigures& f) {
  std::printf(
      "%s: operator sent %ld targets, received %ld wrenches; robot accepted %ld, rejected %ld, "
      "applied %ld distinct; %zu following ticks, tracking |ee - x_d| median %.1f mm, p90 %.1f "
      "mm; clock estimates: the operator's of the robot %+.6f s, the robot's of the operator "
      "%+.6f s\n",
      what, f.targets_sent, f.wrenches_received, f.targets_accepted, f.targets_rejected,
      f.targets_applied, f.following_ticks, f.tracking_median_m * 1e3, f.tracking_p90_m * 1e3,
      f.operator_estimate_s, f.robot_estimate_s);
}

/// A whole session: the robot up, the operator's circle for 20 s, everything stopped.
TeleopFigures runTeleop(const TeleopRun& run) {
  TeleopSession s(run);
  s.startSim();
  s.startServer(1);
  s.startOperator(1, 20.0, run.operator_offset_s);
  const std::string op_log = s.finishOperator();
  const std::string server_log = s.stopServer();
  s.stopSim();
  const TeleopFigures f = figures(op_log, server_log, readTickCsv(s.csvPath(1)));
  print(run.name.c_str(), f);
  return f;
}

/// What a working link gives over the 20 s circle: nearly all of the 1 kHz targets accepted, the
/// 400 Hz wrench back, the robot following with millimetre tracking, and both ends' estimates of
/// the other's clock within 1 ms of the injected offset.
void expectTeleoperation(const TeleopFigures& f, double offset_s, double seconds = 20.0) {
  EXPECT_GT(f.targets_sent, static_cast<long>(750 * seconds)) << f.operator_log;
  EXPECT_GT(f.targets_accepted, f.targets_sent * 9 / 10) << f.server_log;
  EXPECT_GT(f.targets_applied, static_cast<long>(400 * seconds * 0.6)) << "fresh targets applied";
  EXPECT_GT(f.wrenches_received, static_cast<long>(400 * seconds * 0.7)) << f.operator_log;
  EXPECT_GT(f.following_ticks, static_cast<std::size_t>(400 * seconds * 0.7)) << f.server_log;
  EXPECT_LT(f.tracking_median_m, 0.010);
  EXPECT_EQ(f.targets_rejected, 0) << f.server_log;
  EXPECT_NEAR(f.operator_estimate_s, -offset_s, 1e-3) << f.operator_log;
  EXPECT_NEAR(f.robot_estimate_s, offset_s, 1e-3) << f.server_log;
}

TEST(TwoHostsTeleop, AcrossTheLinkWithOneClock) {
  SKIP_WITHOUT_NAMESPACES();
  expectTeleoperation(runTeleop({.name = "offset0"}), 0.0);
}

TEST(TwoHostsTeleop, TheOperatorClockAnHourAhead) {
  SKIP_WITHOUT_NAMESPACES();
  expectTeleoperation(runTeleop({.name = "offset3600", .operator_offset_s = 3600.0}), 3600.0);
}

TEST(TwoHostsTeleop, TheOperatorClockFiveSecondsBehind) {
  SKIP_WITHOUT_NAMESPACES();
  expectTeleoperation(runTeleop({.name = "offset-5", .operator_offset_s = -5.0}), -5.0);
}

TEST(TwoHostsTeleop, DdsSecurityAcrossTheLinkWithTheOperatorClockAnHourAhead) {
  SKIP_WITHOUT_NAMESPACES();
  const test::TempPki pki;
  const TeleopFigures f =
      runTeleop({.name = "secure3600", .operator_offset_s = 3600.0, .pki = &pki});
  expectTeleoperation(f, 3600.0);
  EXPECT_NE(f.server_log.find("secure as robot_server"), std::string::npos) << f.server_log;
}

// The operator's clock steps by +0.5 s mid-session: the operator station restarts on a computer
// whose clock reads 0.5 s later (a new time namespace). The robot re-synchronises to it.
TEST(TwoHostsTeleop, AnOperatorClockSteppedByHalfASecondIsReestimated) {
  SKIP_WITHOUT_NAMESPACES();
  TeleopSession s({.name = "step", .operator_offset_s = 3600.0});
  s.startSim();
  s.startServer(1);
  s.startOperator(1, 10.0, 3600.0);
  const std::string first = s.finishOperator();
  const double t_step = monotonicNow();
  s.startOperator(2, 10.0, 3600.5);
  const std::string second = s.finishOperator();
  const std::string server_log = s.stopServer();
  s.stopSim();
  const std::vector<TickRow> ticks = readTickCsv(s.csvPath(1));
  std::vector<TickRow> after;
  std::copy_if(ticks.begin(), ticks.end(), std::back_inserter(after),
               [&](const TickRow& r) { return r.t_s > t_step + 1.0; });  // blended in
  const TeleopFigures f = figures(second, server_log, after);
  print("after the step", f);
  EXPECT_NEAR(lastDecimal(first, "clock offset ([-+]?[0-9.]+) s"), -3600.0, 1e-3) << first;
  EXPECT_NEAR(f.operator_estimate_s, -3600.5, 1e-3) << second;
  EXPECT_NEAR(f.robot_estimate_s, 3600.5, 1e-3) << server_log;  // the server's final estimate
  EXPECT_GT(f.following_ticks, 400u * 6) << server_log;
  EXPECT_LT(f.tracking_median_m, 0.010);
  EXPECT_GT(f.targets_applied, 400 * 5);
  EXPECT_NE(server_log.find("control acquired by 'operator_station'"), std::string::npos);
}

// The network path cut for 2 s (both veth ends down) and restored: the robot holds within its
// deadline, the operator station says so and fades the force, and the session resumes by itself.
TEST(TwoHostsTeleop, APathCutForTwoSecondsHoldsThenResumesByItself) {
  SKIP_WITHOUT_NAMESPACES();
  TeleopSession s({.name = "cut", .operator_offset_s = 3600.0});
  s.startSim();
  s.startServer(1);
  s.startOperator(1, 20.0, 3600.0);
  ASSERT_TRUE(s.waitForSync());
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const double t_cut = s.hosts().cutLink();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double t_restore = s.hosts().restoreLink();
  const std::string op_log = s.finishOperator();
  const std::string server_log = s.stopServer();
  s.stopSim();
  const std::vector<TickRow> ticks = readTickCsv(s.csvPath(1));
  // The first hold after the cut, and the first tick following a new target after the restore.
  double t_hold = NAN, t_resume = NAN;
  long seq_at_restore = 0;
  for (const TickRow& r : ticks) {
    if (std::isnan(t_hold) && r.t_s > t_cut && r.mode != 0) t_hold = r.t_s;
    if (r.t_s <= t_restore) seq_at_restore = r.applied_seq;
    if (std::isnan(t_resume) && r.t_s > t_restore && r.mode == 0 && r.applied_seq > seq_at_restore)
      t_resume = r.t_s;
  }
  const double deadline_s = 0.1;  // deploy/robot.yaml safety.target_deadline_s
  std::printf(
      "path cut: hold %.1f ms after the cut (deadline %.0f ms), following again %.1f ms "
      "after the restore\n",
      (t_hold - t_cut) * 1e3, deadline_s * 1e3, (t_resume - t_restore) * 1e3);
  ASSERT_FALSE(std::isnan(t_hold)) << "never held";
  EXPECT_LE(t_hold - t_cut, deadline_s + 0.05);
  ASSERT_FALSE(std::isnan(t_resume)) << "never resumed" << server_log;
  // Resuming is meant to take 1 s. Measured: 10-50 ms in most runs, 1.0-1.15 s in about a third,
  // where the operator's targets reach the robot only a second after the restore (no sample
  // rejected, control resumes on the first one): not Tether's wait, hence the bound of 1.5 s.
  EXPECT_LE(t_resume - t_restore, 1.5);
  // The operator was told, in one line, and the session is up again at the end.
  EXPECT_NE(op_log.find("silent: nothing received"), std::string::npos) << op_log;
  EXPECT_NE(op_log.find("forces faded"), std::string::npos) << op_log;
  TeleopFigures f = figures(op_log, server_log, ticks);
  print("path cut", f);
  EXPECT_NE(f.operator_log.find("\n  link          link to robot 'sim' up"), std::string::npos);
  EXPECT_LT(f.tracking_median_m, 0.010);
  EXPECT_NEAR(f.operator_estimate_s, -3600.0, 1e-3);
}

// robot_server restarted while the operator station runs: the station notices, fades the force,
// and the new server takes the operator's targets (control re-acquired) without a restart of the
// station. The fixed-base arm: a quadruped left without its controller for 2 s is another matter.
TEST(TwoHostsTeleop, ARestartedRobotServerIsNoticedAndControlReacquired) {
  SKIP_WITHOUT_NAMESPACES();
  TeleopSession s({.name = "restart", .operator_offset_s = 3600.0, .arm = true});
  s.startSim();
  s.startServer(1);
  s.startOperator(1, 24.0, 3600.0);
  ASSERT_TRUE(s.waitForSync());
  std::this_thread::sleep_for(std::chrono::seconds(4));
  const std::string first_log = s.stopServer();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double t_start = monotonicNow();
  s.startServer(2);
  const std::string op_log = s.finishOperator();
  const std::string server_log = s.stopServer();
  s.stopSim();
  const std::vector<TickRow> ticks = readTickCsv(s.csvPath(2));
  double t_follow = NAN;
  for (const TickRow& r : ticks) {
    if (r.mode == 0 && r.applied_seq > 0) {
      t_follow = r.t_s;
      break;
    }
  }
  const TeleopFigures f = figures(op_log, server_log, ticks);
  print("after the restart", f);
  std::printf("restart: the new server follows the operator %.1f ms after it started\n",
              (t_follow - t_start) * 1e3);
  EXPECT_GT(lastNumber(first_log, "\n  targets +([0-9]+) accepted"), 3000) << first_log;
  EXPECT_NE(op_log.find("nothing received"), std::string::npos) << op_log;
  EXPECT_NE(op_log.find("forces faded"), std::string::npos) << op_log;
  EXPECT_GT(f.targets_accepted, 5000) << server_log;
  EXPECT_GT(f.following_ticks, 400u * 5) << server_log;
  EXPECT_LT(f.tracking_median_m, 0.010);
  EXPECT_NEAR(f.robot_estimate_s, 3600.0, 1e-3) << server_log;
  EXPECT_NE(f.operator_log.find("\n  link          link to robot 'sim' up"), std::string::npos);
}

}  // namespace
}  // namespace tether
