// bench_bridge: what tether_bridge costs next to the session it watches. Runs a real-time session
// (sim_robot, robot_server, operator_station over DDS) with tether_bridge recording MCAP and one
// watching client (the official @foxglove/ws-protocol client, when build/npm has it), then prints
// each process's CPU (% of one core over the run) and the recording rate in MB/min.
//   bench_bridge [--seconds 30] [--quick] [--domain 230] [--compression zstd|none] [--json]
// --quick: a 5 s session (for the suite). --json: one JSON object on stdout, nothing else there.
// Real time: run it alone (flock /tmp/tether-rt.lock build/bin/bench_bridge). The processes' logs
// and the recording go to <build>/bench-bridge; the watching client comes from <build>/npm.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "test/protocol/child_process.hpp"
#include "tether_source_paths.hpp"

namespace {

using tether::test::ChildProcess;

/// utime + stime of a process [s]; 0 when it is gone.
double cpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14) utime = std::stod(f);
    if (i == 15) stime = std::stod(f);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

std::string shell(const std::string& command, const std::string& out, const std::string& log) {
  return "exec " + command + " > " + out + " 2> " + log;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 30.0;
  int domain = 230;
  bool json_out = false;
  std::string compression = "zstd";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json_out = true;
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (a == "--quick") {
      seconds = 5.0;
    } else if (a == "--domain" && i + 1 < argc) {
      domain = std::atoi(argv[++i]);
    } else if (a == "--compression" && i + 1 < argc) {
      compression = argv[++i];
    } else {
      std::fprintf(stderr,
                   "bench_bridge: unknown option '%s' (--seconds S, --quick, --domain N, "
                   "--compression zstd|none, --json)\n",
                   a.c_str());
      return 2;
    }
  }
  if (seconds < 5.0 || domain < 0 || domain > 232) {
    std::fprintf(stderr, "bench_bridge: --seconds must be >= 5 and --domain 0 .. 232\n");
    return 2;
  }
  const std::string root = TETHER_SOURCE_DIR;
  const std::string build = TETHER_BUILD_DIR;
  const std::string dir = build + "/bench-bridge";
  std::filesystem::create_directories(dir);
  const std::string mcap = dir + "/session.mcap";
  const std::string d = std::to_string(domain);
  const int port = 18000 + domain;

  ChildProcess sim(
      {"/bin/sh", "-c",
       shell(std::string(TETHER_SIM_ROBOT_EXE) + " --dds --domain " + d + " --robot-name sim",
             "/dev/null", dir + "/sim_robot.log")});
  ChildProcess server({"/bin/sh", "-c",
                       shell(std::string(TETHER_ROBOT_SERVER_EXE) + " --sim dds --domain " + d,
                             "/dev/null", dir + "/robot_server.log")});
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ChildProcess op(
      {"/bin/sh", "-c",
       shell(std::string(TETHER_OPERATOR_STATION_EXE) + " --link dds --domain " + d +
                 " --device sim --motion circle --duration " + std::to_string(seconds + 10),
             "/dev/null", dir + "/operator.log")});
  ChildProcess bridge(
      {"/bin/sh", "-c",
       shell(std::string(TETHER_BRIDGE_EXE) + " --domain " + d + " --port " + std::to_string(port) +
                 " --record " + mcap + " --record-compression " + compression + " --json",
             dir + "/bridge.json", dir + "/bridge.log")});
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const std::string npm = build + "/npm/node_modules";
  const bool client = std::filesystem::exists(npm + "/@foxglove/ws-protocol");
  std::unique_ptr<ChildProcess> watch;
  if (client) {
    setenv("NODE_PATH", npm.c_str(), 1);
    watch = std::make_unique<ChildProcess>(
        std::vector<std::string>{"node", root + "/test/bridge/js/bridge_client.js", "--url",
                                 "ws://127.0.0.1:" + std::to_string(port), "--out",
                                 dir + "/watch.json", "--seconds", std::to_string(seconds + 5),
                                 "--mode", "watch"},
        true, dir + "/watch.log");
  }
  const double cpu0[4] = {cpuSeconds(sim.pid()), cpuSeconds(server.pid()), cpuSeconds(op.pid()),
                          cpuSeconds(bridge.pid())};
  const std::uintmax_t bytes0 =
      std::filesystem::exists(mcap) ? std::filesystem::file_size(mcap) : 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu1[4] = {cpuSeconds(sim.pid()), cpuSeconds(server.pid()), cpuSeconds(op.pid()),
                          cpuSeconds(bridge.pid())};
  bridge.terminate();
  const int bridge_rc = bridge.wait(15.0);
  op.terminate();
  op.wait(15.0);
  server.terminate();
  server.wait(15.0);
  sim.terminate();
  sim.wait(15.0);
  if (watch) watch->terminate();

  std::ifstream counts_in(dir + "/bridge.json");
  const nlohmann::json counts = nlohmann::json::parse(counts_in, nullptr, false);
  if (bridge_rc != 0 || counts.is_discarded()) {
    std::fprintf(stderr, "bench_bridge: tether_bridge failed (status %d); see %s/bridge.log\n",
                 bridge_rc, dir.c_str());
    return 1;
  }
  // The file grows by chunks: its rate is the growth over the measured window, to one chunk.
  const double mb = (static_cast<double>(std::filesystem::file_size(mcap)) - bytes0) / 1e6;
  const double total_mb = static_cast<double>(std::filesystem::file_size(mcap)) / 1e6;
  const double uncompressed_mb = counts["recording"].value("uncompressed_bytes", 0.0) / 1e6;
  const char* names[4] = {"sim_robot", "robot_server", "operator_station", "tether_bridge"};
  nlohmann::json cpu;
  for (int i = 0; i < 4; ++i) cpu[names[i]] = 100.0 * (cpu1[i] - cpu0[i]) / elapsed;
  const nlohmann::json result = {{"seconds", elapsed},
                                 {"cpu_percent_of_one_core", cpu},
                                 {"cores", std::thread::hardware_concurrency()},
                                 {"watching_clients", client ? 1 : 0},
                                 {"compression", compression},
                                 {"recording_mb_per_min", mb / (elapsed / 60.0)},
                                 {"recording_mb", total_mb},
                                 {"records_uncompressed_mb", uncompressed_mb},
                                 {"messages_published", counts["messages_published"]},
                                 {"frames_sent", counts["frames_sent"]}};
  if (json_out) {
    std::printf("%s\n", result.dump().c_str());
    return 0;
  }
  std::printf("bench_bridge: %.0f s real-time session, %d watching client(s), %u cores\n", elapsed,
              client ? 1 : 0, std::thread::hardware_concurrency());
  std::printf(
      "  CPU (%% of one core): sim_robot %.1f, robot_server %.1f, operator_station %.1f, "
      "tether_bridge %.1f\n",
      cpu[names[0]].get<double>(), cpu[names[1]].get<double>(), cpu[names[2]].get<double>(),
      cpu[names[3]].get<double>());
  std::printf(
      "  recording (%s): %.2f MB/min (%.1f MB in all; %.1f MB of records before "
      "compression); %s messages published, %s frames sent\n",
      compression.c_str(), result["recording_mb_per_min"].get<double>(), total_mb, uncompressed_mb,
      counts["messages_published"].dump().c_str(), counts["frames_sent"].dump().c_str());
  return 0;
}
