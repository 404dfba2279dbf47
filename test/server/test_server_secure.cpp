// robot_server in secure mode (DDS Security, keys from deploy/security/make-pki.sh): a plain
// participant is never matched and none of its targets is applied; an operator with valid
// credentials acquires control and drives the end-effector to its target. DDS domain 170.

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "protocol/control_authority.hpp"
#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "protocol/security.hpp"
#include "protocol/streams.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/pki_util.hpp"
#include "test/server/operator_stub.hpp"

namespace tether {
namespace {

using test::ChildProcess;

TEST(ServerSecure, PlainIntruderIsNotMatchedAndACredentialedOperatorDrives) {
  useTetherDdsConfig();
  test::TempPki pki;
  const std::string log =
      std::string(TETHER_SOURCE_DIR) + "/build/test-output-robot_server_secure.log";
  ChildProcess server({TETHER_ROBOT_SERVER_EXE, "--secure", "--pki", pki.dir(), "--domain", "170",
                       "--duration", "60", "--hold-on-exit", "0.2"},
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
  {
    const test::TargetStreamer stream(targets, goal);
    std::this_thread::sleep_for(std::chrono::seconds(8));
    statuses.takeLatest(status);
  }
  const double err = std::hypot(status.ee_pose_world.position[0] - goal[0],
                                status.ee_pose_world.position[1] - goal[1],
                                status.ee_pose_world.position[2] - goal[2]);
  std::printf("secure: end-effector %.4f m from the target, holder '%s', %llu targets received\n",
              err, status.control_holder,
              static_cast<unsigned long long>(status.target_link.received));
  EXPECT_EQ(status.mode, tether_ROBOT_MODE_RUNNING);
  EXPECT_STREQ(status.control_holder, "secure_operator");
  EXPECT_LT(err, 0.015) << test::readFile(log);
  server.terminate();
  EXPECT_EQ(server.wait(15.0), 0) << test::readFile(log);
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

}  // namespace
}  // namespace tether
