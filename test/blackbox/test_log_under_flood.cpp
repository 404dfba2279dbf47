// The four executables of a session (sim_robot, robot_server --sim dds, operator_station,
// tether_bridge) under a flood of malformed samples on every stream of the robot: for 10 s,
// tether_hostile_peer writes one sample per millisecond per stream that fails deserialisation in
// every reader (one Cyclone warning each). Each executable's log grows by less than 100 kB over
// the flood, and the flood did reach it (Cyclone's lines in that log, forwarded and counted as
// suppressed, number in the thousands). Once under Tether's Cyclone configuration and once under
// a user's (CYCLONEDDS_URI naming the shipped deploy/cyclonedds.xml, which traces warnings to
// stderr). Domains 215 and 216, WebSocket ports 18615 and 18616. Label integration, RUN_SERIAL
// (real time).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "protocol/streams.hpp"
#include "test/bridge/session_util.hpp"
#include "test/protocol/child_process.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

using test::ChildProcess;
using test::readText;
using test::shell;

constexpr double kFloodSeconds = 10.0;
constexpr long kLogBound = 100'000;  // bytes per executable over the flood

struct Executable {
  std::string name;
  std::string command;  // its arguments after the executable
  int streams_read;     // how many of the flooded streams it reads
};

std::string shippedConfig() {
  return std::string(TETHER_SOURCE_DIR) + "/deploy/cyclonedds.xml";
}

long fileSize(const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  return error ? 0 : static_cast<long>(size);
}

/// Cyclone's lines in a log: those forwarded ("Cyclone DDS: ...: deserialization tether/...") and
/// those the budget counted as suppressed ("Cyclone DDS: N more log lines suppressed ...").
struct CycloneLines {
  long forwarded = 0;
  long suppressed = 0;
};

CycloneLines cycloneLines(const std::string& text) {
  CycloneLines lines;
  std::size_t at = 0;
  while ((at = text.find(": deserialization tether/", at)) != std::string::npos) {
    ++lines.forwarded;
    ++at;
  }
  const std::string summary = "Cyclone DDS: ";
  const std::string suppressed = " more log lines suppressed";
  for (at = text.find(suppressed); at != std::string::npos; at = text.find(suppressed, at + 1)) {
    const std::size_t start = text.rfind(summary, at);
    if (start == std::string::npos) continue;
    const std::string count = text.substr(start + summary.size(), at - start - summary.size());
    if (!count.empty() && count.find_first_not_of("0123456789") == std::string::npos) {
      lines.suppressed += std::stol(count);
    }
  }
  return lines;
}

/// Runs the session on `domain` with `environment` (assignments and unsets for env(1)) and floods
/// it; checks each executable's log growth.
void floodTheSession(int domain, const std::string& environment, const std::string& label) {
  const std::string dir = std::string(TETHER_SOURCE_DIR) + "/build/test-output-log-flood-" + label;
  std::filesystem::create_directories(dir);
  const std::string d = std::to_string(domain);
  const std::string urdf =
      std::string(TETHER_SOURCE_DIR) + "/deploy/robots/quadruped_manipulator.urdf";
  const std::vector<Executable> executables = {
      {"sim_robot",
       std::string(TETHER_SIM_ROBOT_EXE) + " --dds --domain " + d +
           " --robot-name sim --duration 24",
       1},  // command
      {"robot_server",
       std::string(TETHER_ROBOT_SERVER_EXE) + " --sim dds --domain " + d + " --duration 23",
       4},  // target, state, estop, control_request
      {"operator_station",
       std::string(TETHER_OPERATOR_STATION_EXE) + " --link dds --domain " + d +
           " --device sim --motion circle --duration 20",
       3},  // wrench, status, control
      {"tether_bridge",
       std::string(TETHER_BRIDGE_EXE) + " --domain " + d + " --port " +
           std::to_string(18400 + domain) + " --urdf " + urdf + " --duration 22",
       8},  // all but command and control_request
  };
  std::vector<std::unique_ptr<ChildProcess>> children;
  for (const Executable& e : executables) {
    children.push_back(std::make_unique<ChildProcess>(
        std::vector<std::string>{"/bin/sh", "-c",
                                 shell("env " + environment + " " + e.command,
                                       dir + "/" + e.name + ".out", dir + "/" + e.name + ".log")}));
  }
  std::this_thread::sleep_for(std::chrono::seconds(5));  // up, matched, the operator driving
  for (std::size_t i = 0; i < children.size(); ++i) {
    ASSERT_TRUE(children[i]->running())
        << executables[i].name
        << " stopped: " << readText(dir + "/" + executables[i].name + ".log");
  }
  std::vector<long> before;
  for (const Executable& e : executables) before.push_back(fileSize(dir + "/" + e.name + ".log"));

  // Every stream of tether/sim/, under the names this wire version uses.
  const std::vector<std::string> streams = {
      "tether::TeleopTarget:" + topicName("sim", Stream::kTarget),
      "tether::WrenchFeedback:" + topicName("sim", Stream::kWrench),
      "tether::RobotStatus:tether/sim/status",
      "tether::RobotState:tether/sim/state",
      "tether::JointCommand:tether/sim/command",
      "tether::ControlGrant:tether/sim/control",
      "tether::RobotObservation:tether/sim/observed",
      "tether::OperatorRendered:tether/sim/operator_rendered",
      "estop:tether/sim/estop",
      "control_request:tether/sim/control_request",
  };
  // The peer is no Tether process: it finds them with the shipped file's discovery settings.
  std::string peer_command = "env CYCLONEDDS_URI=file://" + shippedConfig() + " " +
                             TETHER_HOSTILE_PEER_EXE + " " + d + " " +
                             std::to_string(kFloodSeconds) + " 1";
  for (const std::string& s : streams) peer_command += " " + s;
  ChildProcess peer({"/bin/sh", "-c", shell(peer_command, dir + "/peer.out", dir + "/peer.log")});
  ASSERT_EQ(peer.wait(kFloodSeconds + 30.0), 0) << readText(dir + "/peer.log");
  std::printf("[%s] hostile peer: %s", label.c_str(), readText(dir + "/peer.out").c_str());

  std::vector<long> after;
  for (const Executable& e : executables) after.push_back(fileSize(dir + "/" + e.name + ".log"));
  for (std::size_t i = 0; i < children.size(); ++i) {
    EXPECT_EQ(children[i]->wait(40.0), 0)
        << executables[i].name << ": " << readText(dir + "/" + executables[i].name + ".log");
  }
  for (std::size_t i = 0; i < executables.size(); ++i) {
    const std::string log = readText(dir + "/" + executables[i].name + ".log");
    const long grown = after[i] - before[i];
    const CycloneLines lines =
        cycloneLines(log.substr(static_cast<std::size_t>(std::min<long>(before[i], log.size()))));
    std::printf(
        "[%s] %s: log grew %ld bytes over the %.0f s flood; Cyclone lines since its start: %ld "
        "forwarded, %ld counted as suppressed\n",
        label.c_str(), executables[i].name.c_str(), grown, kFloodSeconds, lines.forwarded,
        lines.suppressed);
    EXPECT_LT(grown, kLogBound) << executables[i].name;
    // The flood reached it: each stream at 1 kHz for 10 s is 10,000 warnings in each of its
    // readers, of which the budget forwards 5 a second and counts the rest (told every 5 s and at
    // exit). The peer's writers are reliable but keep the last sample only: a reader stalled
    // long enough on a loaded machine (its socket's buffer full) loses the ones overwritten
    // meanwhile, so 90 % must arrive (all did in every run seen).
    const long expected = 10'000L * executables[i].streams_read;
    EXPECT_GE(lines.forwarded + lines.suppressed, expected * 90 / 100) << executables[i].name;
    EXPECT_LT(lines.forwarded + lines.suppressed, expected + 10'000) << executables[i].name;
  }
}

TEST(LogUnderFlood, EachExecutablesLogStaysBoundedUnderTethersConfiguration) {
  floodTheSession(215, "-u CYCLONEDDS_URI -u TETHER_DDS_URI", "tether-config");
}

TEST(LogUnderFlood, EachExecutablesLogStaysBoundedUnderTheUsersConfiguration) {
  floodTheSession(216, "-u TETHER_DDS_URI CYCLONEDDS_URI=file://" + shippedConfig(), "user-config");
}

}  // namespace
}  // namespace tether
