// DDS Security between real processes (Cyclone 0.10.2's plugins): a secure operator drives a secure
// robot; a participant without credentials, or with a valid identity that may not write targets,
// gets none of its targets through; tampered or foreign-signed permissions are refused at start.
// This process and the tether_protocol_peer child each hold one identity of a PKI made by
// deploy/security/make-pki.sh. Domains 190-195.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <vector>

#include "protocol/control_authority.hpp"
#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "protocol/security.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/peer.hpp"
#include "test/protocol/pki_util.hpp"

namespace tether {
namespace {

/// Targets at 1 kHz until the first echo is back (matching precedes the exchange of the crypto
/// keys, so the first samples of a secure link may not get through), then `count` more, numbered
/// 1..count; returns the echoes of those.
std::vector<tether_WrenchFeedback> driveEchoPeer(const Participant& participant, int count) {
  SteadyClock clock;
  Topic<tether_TeleopTarget> target_topic(participant, "sim");
  Topic<tether_WrenchFeedback> wrench_topic(participant, "sim");
  Writer<tether_TeleopTarget> targets(participant, target_topic);
  Reader<tether_WrenchFeedback> wrenches(participant, wrench_topic);
  constexpr unsigned long long kWarmupBase = 1'000'000;  // warm-up sequence numbers
  std::mutex mutex;
  std::vector<tether_WrenchFeedback> received;
  received.reserve(static_cast<std::size_t>(count));
  std::atomic<bool> echoed{false};
  ReceiveThread receive(participant);
  receive.add(wrenches, [&](const tether_WrenchFeedback& fb, const dds_sample_info_t&) {
    echoed.store(true);
    if (fb.applied_target_seq >= kWarmupBase) return;
    std::lock_guard lock(mutex);
    received.push_back(fb);
  });
  receive.start();
  if (!test::waitFor([&] { return targets.matchedReaders() > 0 && wrenches.matchedWriters() > 0; },
                     30.0)) {
    ADD_FAILURE() << "the secure echo peer did not match within 30 s";
    return {};
  }
  tether_TeleopTarget t{};
  const TimeNs warmup_end = clock.now() + 10 * kNsPerSecond;
  for (unsigned long long k = kWarmupBase; !echoed.load() && clock.now() < warmup_end; ++k) {
    clock.sleepUntil(clock.now() + 1'000'000);
    test::senderTarget(k, t);
    t.stamp_ns = clock.now();
    targets.write(t);
  }
  if (!echoed.load()) {
    ADD_FAILURE() << "no echo within 10 s of matching";
    return {};
  }
  const TimeNs start = clock.now();
  for (int k = 1; k <= count; ++k) {
    clock.sleepUntil(start + k * 1'000'000);
    test::senderTarget(static_cast<unsigned long long>(k), t);
    t.stamp_ns = clock.now();
    targets.write(t);
  }
  test::waitFor(
      [&] {
        std::lock_guard lock(mutex);
        return !received.empty() &&
               received.back().applied_target_seq == static_cast<unsigned>(count);
      },
      5.0);
  receive.stop();
  return received;
}

void expectExactEchoes(const std::vector<tether_WrenchFeedback>& received, int count) {
  // Best effort, keep-last 1 at 1 kHz: a loaded machine (sanitizers, tests in parallel) drops some;
  // what came back must be exact and in order.
  ASSERT_GE(received.size(), static_cast<std::size_t>(count / 5));
  std::uint64_t previous = 0;
  for (const tether_WrenchFeedback& fb : received) {
    ASSERT_GE(fb.applied_target_seq, 1u);
    ASSERT_LE(fb.applied_target_seq, static_cast<std::uint64_t>(count));
    EXPECT_GT(fb.applied_target_seq, previous);
    previous = fb.applied_target_seq;
    tether_TeleopTarget t{};
    test::senderTarget(fb.applied_target_seq, t);
    tether_WrenchFeedback expected{};
    test::echoWrench(t, expected);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(fb.force_world[i], expected.force_world[i]);
      EXPECT_EQ(fb.torque_world[i], expected.torque_world[i]);
    }
  }
}

TEST(ProtocolSecurity, SecureOperatorDrivesSecureRobot) {
  useTetherDdsConfig();
  test::TempPki pki;
  constexpr dds_domainid_t kDomain = 190;
  test::ChildProcess robot({TETHER_PEER_EXE, "echo", "--domain", std::to_string(kDomain),
                            "--seconds", "60", "--pki", pki.dir(), "--participant",
                            "robot_server"});
  Participant participant(kDomain, SecurityOptions::fromPkiDir(pki.dir(), "operator_station"));
  EXPECT_TRUE(participant.secure());
  constexpr int kCount = 1000;
  const std::vector<tether_WrenchFeedback> received = driveEchoPeer(participant, kCount);
  expectExactEchoes(received, kCount);
  robot.terminate();
  EXPECT_EQ(robot.wait(20.0), 0);
}

TEST(ProtocolSecurity, ConfigurationXmlRouteMatchesTheQosRoute) {
  // The other way Cyclone 0.10.2 takes security: Domain/Security in a configuration string made
  // from deploy/cyclonedds-secure.xml, given to dds_create_domain; the robot uses QoS properties.
  useTetherDdsConfig();
  test::TempPki pki;
  constexpr dds_domainid_t kDomain = 191;
  test::ChildProcess robot({TETHER_PEER_EXE, "echo", "--domain", std::to_string(kDomain),
                            "--seconds", "60", "--pki", pki.dir(), "--participant",
                            "robot_server"});
  const SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  checkSecurityFiles(o);
  const std::string xml = secureDdsConfig(o, defaultSecureDdsConfigPath());
  Entity domain(checkEntity(dds_create_domain(kDomain, xml.c_str()), "create secure domain"));
  Participant participant(kDomain);  // no QoS: security comes from the domain's configuration
  constexpr int kCount = 500;
  expectExactEchoes(driveEchoPeer(participant, kCount), kCount);
}

/// A secure robot_server reader of targets in this process; counts what arrives.
struct SecureRobot {
  SecureRobot(dds_domainid_t domain, const std::string& pki)
      : participant(domain, SecurityOptions::fromPkiDir(pki, "robot_server")),
        topic(participant, "sim"),
        reader(participant, topic) {
    reader.onData([this](const tether_TeleopTarget&, const dds_sample_info_t&) { ++samples; });
  }
  Participant participant;
  Topic<tether_TeleopTarget> topic;
  Reader<tether_TeleopTarget> reader;
  std::atomic<std::uint64_t> samples{0};
};

TEST(ProtocolSecurity, ParticipantWithoutCredentialsIsNotMatched) {
  useTetherDdsConfig();
  test::TempPki pki;
  constexpr dds_domainid_t kDomain = 192;
  SecureRobot robot(kDomain, pki.dir());
  // A plain sender: discovers the robot's participant but never matches its reader.
  test::ChildProcess intruder({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain),
                               "--seconds", "2", "--discovery-timeout", "6"});
  EXPECT_EQ(intruder.wait(30.0), 1) << "the plain sender must find no matching reader";
  EXPECT_EQ(robot.reader.matchedWriters(), 0u);
  EXPECT_EQ(robot.samples.load(), 0u);
  // The same sender with the operator's credentials gets through: the reader does work.
  test::ChildProcess op({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain), "--seconds",
                         "2", "--pki", pki.dir(), "--participant", "operator_station"});
  EXPECT_EQ(op.wait(30.0), 0);
  EXPECT_GE(robot.samples.load(), 1000u);
  EXPECT_LE(robot.samples.load(), 2000u);
}

TEST(ProtocolSecurity, IdentityWithoutWritePermissionCannotInjectTargets) {
  useTetherDdsConfig();
  test::TempPki pki;
  constexpr dds_domainid_t kDomain = 193;
  SecureRobot robot(kDomain, pki.dir());
  // sim_robot is authenticated (same identity CA) but may publish only tether/*/state.
  test::ChildProcess sim({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain), "--seconds",
                          "2", "--discovery-timeout", "6", "--pki", pki.dir(), "--participant",
                          "sim_robot"});
  EXPECT_EQ(sim.wait(30.0), 3) << "its target writer must be refused by its permissions";
  SteadyClock clock;
  clock.sleepUntil(clock.now() + 500'000'000);
  EXPECT_EQ(robot.reader.matchedWriters(), 0u);
  EXPECT_EQ(robot.samples.load(), 0u);
  // A second operator identity may: proves the robot listens.
  test::ChildProcess op({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain), "--seconds",
                         "2", "--pki", pki.dir(), "--participant", "operator_station_2"});
  EXPECT_EQ(op.wait(30.0), 0);
  EXPECT_GE(robot.samples.load(), 1000u);
}

TEST(ProtocolSecurity, TamperedPermissionsAreRefusedAtStart) {
  useTetherDdsConfig();
  test::TempPki pki("operator_station");
  constexpr dds_domainid_t kDomain = 194;
  const SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  test::replaceInFile(o.permissions, "<topic>tether/*/control_request</topic>",
                      "<topic>tether/*/command</topic>");
  try {
    Participant participant(kDomain, o);
    ADD_FAILURE() << "a participant was created with tampered permissions";
  } catch (const SecurityError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(o.permissions), std::string::npos) << message;
    EXPECT_NE(message.find("does not verify"), std::string::npos) << message;
  }
  // Cyclone refuses them too when our check is bypassed.
  QosPtr q(dds_create_qos(), &dds_delete_qos);
  addSecurityQos(q.get(), o);
  const dds_entity_t p = dds_create_participant(kDomain, q.get(), nullptr);
  EXPECT_LT(p, 0);
  if (p > 0) dds_delete(p);
}

TEST(ProtocolSecurity, PermissionsOfAnotherCaAreRefusedByCycloneToo) {
  useTetherDdsConfig();
  test::TempPki pki("operator_station");
  test::TempPki other("operator_station");
  constexpr dds_domainid_t kDomain = 195;
  SecurityOptions o = SecurityOptions::fromPkiDir(pki.dir(), "operator_station");
  o.permissions = other.path("operator_station/permissions.p7s");
  EXPECT_THROW(Participant(kDomain, o), SecurityError);
  QosPtr q(dds_create_qos(), &dds_delete_qos);
  addSecurityQos(q.get(), o);
  const dds_entity_t p = dds_create_participant(kDomain, q.get(), nullptr);
  EXPECT_LT(p, 0);
  if (p > 0) dds_delete(p);
}

TEST(ProtocolSecurity, SecureOperatorAcquiresControlAndDrives) {
  // The control topics under the permissions make-pki.sh writes: the operator may request and
  // read grants, the robot server the reverse.
  useTetherDdsConfig();
  test::TempPki pki;
  constexpr dds_domainid_t kDomain = 199;
  SteadyClock clock;
  ControlAuthority authority;
  Participant participant(kDomain, SecurityOptions::fromPkiDir(pki.dir(), "robot_server"));
  Topic<tether_TeleopTarget> topic(participant, "sim");
  EventQueue events;
  ControlServer control(participant, "sim", authority, clock);
  std::atomic<std::uint64_t> accepted{0}, rejected{0};
  Reader<tether_TeleopTarget> reader(participant, topic, &events);
  reader.onData([&](const tether_TeleopTarget&, const dds_sample_info_t& info) {
    (control.acceptTarget(reader, info) ? accepted : rejected).fetch_add(1);
  });
  test::ChildProcess op({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain), "--seconds",
                         "1", "--pki", pki.dir(), "--participant", "operator_station", "--acquire",
                         "operator_station"});
  ASSERT_TRUE(test::waitFor(
      [&] {
        StreamEvent e;
        while (events.poll(e)) control.onTargetEvent(reader, e);
        control.poll();
        return !op.running();
      },
      40.0));
  EXPECT_EQ(op.wait(1.0), 0) << "the secure operator must be granted control";
  EXPECT_GE(accepted.load(), 500u);  // of 1000: the first may precede the key exchange
  EXPECT_EQ(rejected.load(), 0u);
  EXPECT_EQ(authority.state().accepted_targets, accepted.load());
}

}  // namespace
}  // namespace tether
