// robot_server in secure mode (DDS Security, keys from deploy/security/make-pki.sh): a plain
// participant is never matched and none of its targets is applied; an operator with valid
// credentials acquires control and drives the end-effector to its target; a PKI folder with a CA
// key in it is refused at start; the e-stop is taken only from the roles the permissions let stop;
// the bridge watches as its own identity and writes nothing. DDS domains 170, 220, 221, 222 and
// 223.

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cmath>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "protocol/control_authority.hpp"
#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "protocol/security.hpp"
#include "protocol/streams.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/pki_util.hpp"
#include "test/server/operator_stub.hpp"
#include "test/server/realtime_judge.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

using test::ChildProcess;

/// The robot is in its safe stop: HOLD, and the status says "e-stop: ...".
bool stopped(const tether_RobotStatus& s) {
  return s.mode == tether_ROBOT_MODE_HOLD && std::strncmp(s.message, "e-stop:", 7) == 0;
}

TEST(ServerSecure, PlainIntruderIsNotMatchedAndACredentialedOperatorDrives) {
  useTetherDdsConfig();
  test::TempPki pki;
  const std::string log =
      std::string(TETHER_SOURCE_DIR) + "/build/test-output-robot_server_secure.log";
  ChildProcess server({TETHER_ROBOT_SERVER_EXE, "--secure", "--pki", pki.dir(), "--domain", "170",
                       "--duration", "90", "--hold-on-exit", "0.2"},
                      false, log);
  // A plain sender discovers the server but never matches its target reader.
  ChildProcess intruder(
      {TETHER_PEER_EXE, "send", "--domain", "170", "--seconds", "2", "--discovery-timeout", "8"});
  EXPECT_EQ(intruder.wait(40.0), 1) << "the plain sender must find no matching reader";

  Participant participant(170, SecurityOptions::fromPkiDir(pki.dir(), "operator_station"));
  ASSERT_TRUE(participant.secure());
  SteadyClock clock;
  Topic<tether_TeleopTarget> target_topic(participant, "sim");
  Topic<tether_RobotStatus> status_topic(participant, "sim");
  Writer<tether_TeleopTarget> targets(participant, target_topic);
  Reader<tether_RobotStatus> statuses(participant, status_topic);
  ControlClient control(participant, "sim", "secure_operator", clock);
  tether_RobotStatus status{};
  ASSERT_TRUE(test::waitFor(
      [&] {
        statuses.takeLatest(status);
        return status.seq > 0 && status.ee_pose_world.position[2] > 0.3;
      },
      30.0))
      << test::readFile(log);
  // Nothing of the intruder's reached the server.
  EXPECT_EQ(status.target_link.received, 0u);
  EXPECT_EQ(status.mode, tether_ROBOT_MODE_HOLD);
  EXPECT_STREQ(status.control_holder, "");

  const double goal[3] = {status.ee_pose_world.position[0], status.ee_pose_world.position[1] - 0.06,
                          status.ee_pose_world.position[2] - 0.05};
  control.acquire();
  // 8 s, or longer where this machine's MPC is slower (test/server/realtime_judge.hpp).
  test::MpcRateMeter meter;
  const double streamed = test::streamUntilSettled(targets, statuses, goal, 8.0, meter, status);
  const double mpc_hz = meter.median();
  const double err = std::hypot(status.ee_pose_world.position[0] - goal[0],
                                status.ee_pose_world.position[1] - goal[1],
                                status.ee_pose_world.position[2] - goal[2]);
  std::printf(
      "secure: end-effector %.4f m from the target after %.1f s, holder '%s', %llu targets "
      "received, MPC %.1f Hz (median)\n",
      err, streamed, status.control_holder,
      static_cast<unsigned long long>(status.target_link.received), mpc_hz);
  EXPECT_EQ(status.mode, tether_ROBOT_MODE_RUNNING);
  EXPECT_STREQ(status.control_holder, "secure_operator");
  if (meter.enough()) {
    EXPECT_LT(err, test::trackingBound(0.015, 0.0, mpc_hz)) << test::readFile(log);
  }
  server.terminate();
  EXPECT_EQ(server.wait(15.0), 0) << test::readFile(log);
  if (!meter.enough()) {
    GTEST_SKIP() << "the machine reached MPC " << mpc_hz << " Hz, this test needs "
                 << test::kMinMpcHz << " Hz to judge the tracking (" << err
                 << " m from the target; everything else was checked)";
  }
}

// The bridge in a secure session, as its own identity (tether_bridge): it shows the robot from the
// server's observations and writes nothing; another identity (sim_robot's) gets no observation.
// Domain 220, WebSocket port 18620.
TEST(ServerSecure, TheBridgeWatchesASecureSessionAndWritesNothing) {
  useTetherDdsConfig();
  test::TempPki pki;
  const std::string dir = std::string(TETHER_SOURCE_DIR) + "/build/";
  const std::string server_log = dir + "test-output-secure-bridge-server.log";
  const std::string bridge_json = dir + "test-output-secure-bridge.json";
  ChildProcess server({TETHER_ROBOT_SERVER_EXE, "--secure", "--pki", pki.dir(), "--domain", "220",
                       "--duration", "30", "--hold-on-exit", "0.2"},
                      false, server_log);
  ChildProcess bridge({TETHER_BRIDGE_EXE, "--secure", "--pki", pki.dir(), "--domain", "220",
                       "--port", "18620", "--duration", "8", "--json"},
                      false, bridge_json);
  EXPECT_EQ(bridge.wait(40.0), 0) << test::readFile(bridge_json);
  // Its log and then, last, its one JSON line (the child's stdout and stderr share the file).
  const std::string text = test::readFile(bridge_json);
  const std::size_t json_at = text.rfind("\n{");
  ASSERT_NE(json_at, std::string::npos) << text;
  const nlohmann::json out = nlohmann::json::parse(text.substr(json_at + 1));
  std::printf("secure bridge: %s observations, %s statuses, /tf %s (last source %s)\n",
              out["dds"]["observations"].dump().c_str(), out["dds"]["statuses"].dump().c_str(),
              out["published"]["/tf"].dump().c_str(), out["tf_source"]["last"].dump().c_str());
  EXPECT_GT(out["dds"]["observations"].get<int>(), 100);  // 50 Hz for about 8 s
  EXPECT_GT(out["dds"]["statuses"].get<int>(), 20);
  EXPECT_GT(out["published"]["/tf"].get<int>(), 100);
  EXPECT_EQ(out["tf_source"]["last"], "observed");

  // Its identity may write nothing; sim_robot's may not read the observations.
  Participant as_bridge(220, SecurityOptions::fromPkiDir(pki.dir(), "tether_bridge"));
  Topic<tether_TeleopTarget> target_topic(as_bridge, "sim");
  EXPECT_THROW(Writer<tether_TeleopTarget>(as_bridge, target_topic), DdsError);
  Topic<tether_EmergencyStop> estop_topic(as_bridge, "sim");
  EXPECT_THROW(Writer<tether_EmergencyStop>(as_bridge, estop_topic), DdsError);
  // Cyclone creates a reader the permissions do not allow, but the server's writer never matches
  // it: over 3 s sim_robot's identity reads no observation, the bridge's reads them.
  Participant as_sim(220, SecurityOptions::fromPkiDir(pki.dir(), "sim_robot"));
  Topic<tether_RobotObservation> sim_observed(as_sim, "sim");
  Reader<tether_RobotObservation> sim_reader(as_sim, sim_observed);
  Topic<tether_RobotObservation> bridge_observed(as_bridge, "sim");
  Reader<tether_RobotObservation> bridge_reader(as_bridge, bridge_observed);
  tether_RobotObservation observation{};
  EXPECT_TRUE(test::waitFor([&] { return bridge_reader.takeLatest(observation); }, 10.0));
  EXPECT_FALSE(test::waitFor([&] { return sim_reader.takeLatest(observation); }, 3.0));
  // What a secure operator station renders: the bridge's identity reads it, another operator's
  // and the robot server's do not (the station's side refuses to match them), over 3 s of it.
  const std::string operator_log = dir + "test-output-secure-bridge-operator.log";
  ChildProcess op({TETHER_OPERATOR_STATION_EXE, "--link", "dds", "--secure", "--pki", pki.dir(),
                   "--domain", "220", "--device", "sim", "--motion", "circle", "--duration", "6"},
                  false, operator_log);
  Participant as_other(220, SecurityOptions::fromPkiDir(pki.dir(), "operator_station_2"));
  Participant as_robot(220, SecurityOptions::fromPkiDir(pki.dir(), "robot_server"));
  Topic<tether_OperatorRendered> bridge_rendered(as_bridge, "sim");
  Topic<tether_OperatorRendered> other_rendered(as_other, "sim");
  Topic<tether_OperatorRendered> robot_rendered(as_robot, "sim");
  Reader<tether_OperatorRendered> bridge_rendered_reader(as_bridge, bridge_rendered);
  Reader<tether_OperatorRendered> other_reader(as_other, other_rendered);
  Reader<tether_OperatorRendered> robot_reader(as_robot, robot_rendered);
  tether_OperatorRendered rendered{};
  EXPECT_TRUE(test::waitFor([&] { return bridge_rendered_reader.takeLatest(rendered); }, 10.0))
      << test::readFile(operator_log);
  std::uint64_t bridge_got = 0, other_got = 0, robot_got = 0;
  test::waitFor(
      [&] {
        bridge_got += bridge_rendered_reader.takeLatest(rendered) ? 1 : 0;
        other_got += other_reader.takeLatest(rendered) ? 1 : 0;
        robot_got += robot_reader.takeLatest(rendered) ? 1 : 0;
        return false;
      },
      3.0);
  std::printf(
      "operator_rendered over 3 s: the bridge's identity read %llu, another operator's %llu, the "
      "robot server's %llu\n",
      static_cast<unsigned long long>(bridge_got), static_cast<unsigned long long>(other_got),
      static_cast<unsigned long long>(robot_got));
  EXPECT_GT(bridge_got, 50u);
  EXPECT_EQ(other_got, 0u);
  EXPECT_EQ(robot_got, 0u);
  EXPECT_EQ(op.wait(20.0), 0) << test::readFile(operator_log);
  server.terminate();
  EXPECT_EQ(server.wait(15.0), 0) << test::readFile(server_log);
}

TEST(ServerSecure, TamperedPermissionsAreRefusedAtStartNamingTheFile) {
  test::TempPki pki;
  test::replaceInFile(pki.path("robot_server/permissions.p7s"), "<topic>tether/*/command</topic>",
                      "<topic>tether/*/target</topic>");
  const std::string log =
      std::string(TETHER_SOURCE_DIR) + "/build/test-output-robot_server_tampered.log";
  // The error goes to stderr: through a shell into the log.
  ChildProcess server({"/bin/sh", "-c",
                       std::string("exec ") + TETHER_ROBOT_SERVER_EXE + " --secure --pki " +
                           pki.dir() + " --domain 170 --duration 5 2>&1"},
                      false, log);
  EXPECT_EQ(server.wait(20.0), 1);
  const std::string out = test::readFile(log);
  EXPECT_NE(out.find("permissions.p7s"), std::string::npos) << out;
  EXPECT_NE(out.find("does not verify"), std::string::npos) << out;
}

TEST(ServerSecure, APkiFolderWithACaKeyIsRefusedAtStartNamingTheFile) {
  test::TempPki pki("operator_station");
  // The old layout: the permissions CA's key beside the participants' files.
  const std::string key = pki.path("permissions_ca_key.pem");
  std::filesystem::copy_file(pki.caPath("permissions_ca_key.pem"), key);
  for (const std::string exe : {TETHER_ROBOT_SERVER_EXE, TETHER_SIM_ROBOT_EXE}) {
    const std::string name = std::filesystem::path(exe).filename().string();
    const std::string log =
        std::string(TETHER_SOURCE_DIR) + "/build/test-output-" + name + "_ca_key.log";
    const std::string dds = name == "sim_robot" ? " --dds" : "";
    ChildProcess child(
        {"/bin/sh", "-c",
         "exec " + exe + dds + " --secure --pki " + pki.dir() + " --domain 222 --duration 5 2>&1"},
        false, log);
    EXPECT_EQ(child.wait(30.0), 1) << name;
    const std::string out = test::readFile(log);
    EXPECT_NE(out.find("security: private key " + key + " is the key of the permissions CA " +
                       pki.path("permissions_ca.pem") +
                       ": a CA's private key must not be on a participant's computer"),
              std::string::npos)
        << name << ": " << out;
  }
}

/// The safety officer's console of the test below, run as a child process (a second secure
/// identity needs a process of its own): engages its e-stop, holds it 3 s, releases it.
TEST(ServerSecureHelper, DISABLED_SafetyOfficerStops) {
  const char* pki = std::getenv("TETHER_TEST_PKI");
  ASSERT_NE(pki, nullptr);
  Participant participant(221, SecurityOptions::fromPkiDir(pki, "safety_officer"));
  Topic<tether_EmergencyStop> topic(participant, "sim");
  Writer<tether_EmergencyStop> estops(participant, topic);
  ASSERT_TRUE(test::waitFor([&] { return estops.matchedReaders() > 0; }, 40.0));
  std::this_thread::sleep_for(std::chrono::seconds(1));  // the crypto keys follow the match
  SteadyClock clock;
  tether_EmergencyStop stop{};
  std::snprintf(stop.source, sizeof(stop.source), "%s", "safety_officer");
  stop.seq = 1;
  stop.stamp_ns = clock.now();
  stop.engaged = true;
  ASSERT_TRUE(estops.write(stop));
  std::this_thread::sleep_for(std::chrono::seconds(3));
  stop.seq = 2;
  stop.stamp_ns = clock.now();
  stop.engaged = false;
  ASSERT_TRUE(estops.write(stop));
  std::this_thread::sleep_for(std::chrono::seconds(2));
}

TEST(ServerSecure, OnlyTheRolesAllowedToStopAreHeardOnTheEstop) {
  useTetherDdsConfig();
  // Operators may not stop in this PKI; the safety officer may.
  test::TempPki pki("operator_station", "--estop-by safety_officers");
  // The operator's signed permissions do not list the e-stop: Cyclone refuses its e-stop topic
  // and writer (a domain of its own: one secure identity per process and domain).
  {
    Participant plain_operator(223, SecurityOptions::fromPkiDir(pki.dir(), "operator_station"));
    EXPECT_THROW(
        {
          Topic<tether_EmergencyStop> topic(plain_operator, "sim");
          Writer<tether_EmergencyStop> writer(plain_operator, topic);
        },
        DdsError);
  }
  // An operator that patched its own side: a governance without access control on the e-stop
  // (signed with the CA key here, as a patched plugin would skip the check anyway), so its e-stop
  // writer is created in spite of its permissions. robot_server's e-stop reader never matches it
  // (Cyclone 0.10.2 refuses it on the security attributes, which differ from the reader's, before
  // it would check the writer against the operator's permissions).
  const std::string governance = pki.path("operator_station/own_governance.xml");
  test::writeFile(governance, test::readFile(pki.path("governance.xml")));
  test::replaceInFile(governance, "<topic_rule>", R"(<topic_rule>
          <topic_expression>tether/*/estop</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>false</enable_read_access_control>
          <enable_write_access_control>false</enable_write_access_control>
          <metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
        <topic_rule>)");
  SecurityOptions own = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  own.governance = pki.path("operator_station/own_governance.p7s");
  const std::string sign = "openssl smime -sign -text -in '" + governance + "' -out '" +
                           own.governance + "' -signer '" + own.permissions_ca + "' -inkey '" +
                           pki.caPath("permissions_ca_key.pem") + "'";
  ASSERT_EQ(std::system(sign.c_str()), 0);

  const std::string log =
      std::string(TETHER_SOURCE_DIR) + "/build/test-output-robot_server_secure_estop.log";
  ChildProcess server({TETHER_ROBOT_SERVER_EXE, "--secure", "--pki", pki.dir(), "--domain", "221",
                       "--duration", "90", "--hold-on-exit", "0.2"},
                      false, log);
  Participant participant(221, own);
  Topic<tether_RobotStatus> status_topic(participant, "sim");
  Reader<tether_RobotStatus> statuses(participant, status_topic);
  Topic<tether_EmergencyStop> estop_topic(participant, "sim");
  Writer<tether_EmergencyStop> estops(participant, estop_topic);
  tether_RobotStatus status{};
  ASSERT_TRUE(test::waitFor(
      [&] {
        statuses.takeLatest(status);
        return status.seq > 0 && status.mode == tether_ROBOT_MODE_HOLD;
      },
      40.0))
      << test::readFile(log);

  // The operator's e-stops for 4 s: never matched, never taken.
  SteadyClock clock;
  tether_EmergencyStop stop{};
  std::snprintf(stop.source, sizeof(stop.source), "%s", "operator_station");
  stop.engaged = true;
  int faults = 0;
  const TimeNs until = clock.now() + secondsToNs(4.0);
  while (clock.now() < until) {
    ++stop.seq;
    stop.stamp_ns = clock.now();
    estops.write(stop);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (statuses.takeLatest(status) && stopped(status)) ++faults;
  }
  std::printf("e-stop without permission: %llu written, %u readers matched, %d statuses stopped\n",
              static_cast<unsigned long long>(stop.seq), estops.matchedReaders(), faults);
  EXPECT_EQ(estops.matchedReaders(), 0u);
  EXPECT_EQ(faults, 0);
  statuses.takeLatest(status);
  EXPECT_EQ(status.mode, tether_ROBOT_MODE_HOLD);

  // The safety officer's e-stop, from its own process: taken (the safe stop), then released.
  char self[4096] = {};
  ASSERT_GT(readlink("/proc/self/exe", self, sizeof(self) - 1), 0);
  setenv("TETHER_TEST_PKI", pki.dir().c_str(), 1);
  const std::string officer_log =
      std::string(TETHER_SOURCE_DIR) + "/build/test-output-safety_officer_estop.log";
  ChildProcess officer({self, "--gtest_filter=ServerSecureHelper.DISABLED_SafetyOfficerStops",
                        "--gtest_also_run_disabled_tests"},
                       false, officer_log);
  EXPECT_TRUE(test::waitFor(
      [&] {
        statuses.takeLatest(status);
        return stopped(status);
      },
      45.0))
      << test::readFile(officer_log) << test::readFile(log);
  EXPECT_TRUE(test::waitFor(
      [&] {
        statuses.takeLatest(status);
        return status.mode == tether_ROBOT_MODE_HOLD && !stopped(status);
      },
      10.0))
      << test::readFile(log);
  EXPECT_EQ(officer.wait(20.0), 0) << test::readFile(officer_log);
  server.terminate();
  EXPECT_EQ(server.wait(15.0), 0) << test::readFile(log);
  const std::string out = test::readFile(log);
  EXPECT_NE(out.find("e-stop engaged by 'safety_officer'"), std::string::npos) << out;
  EXPECT_EQ(out.find("e-stop engaged by 'operator_station'"), std::string::npos) << out;
}

}  // namespace
}  // namespace tether
