// Adversarial DDS peers against the readers of the robot interface (domains 210-212, which no other
// Tether test uses): rejected states next to the real stream never displace it; commands of a
// participant other than the bound robot server are refused however they are numbered, and a
// restarted server drives again; a flood of samples that fail deserialisation grows the log by a
// bounded number of bytes per second while the real stream keeps arriving.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "robot_server/server/dds_robot_client.hpp"
#include "sim_robot/dds_robot_interface.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

using test::waitFor;

constexpr int kJoints = 6;
constexpr TimeNs kStateTimeout = 50'000'000;  // robot_server's "robot state is silent" limit

tether_RobotState realState(std::uint64_t seq, TimeNs stamp) {
  tether_RobotState s{};
  s.seq = seq;
  s.stamp_ns = stamp;
  s.num_joints = kJoints;
  for (int j = 0; j < kJoints; ++j) s.q[j] = 0.1 * j;
  s.base_pose_world.orientation[0] = 1.0;
  return s;
}

tether_JointCommand command(std::uint64_t seq, TimeNs stamp, double tau) {
  tether_JointCommand c{};
  c.seq = seq;
  c.stamp_ns = stamp;
  c.num_joints = kJoints;
  for (int j = 0; j < kJoints; ++j) {
    c.tau_ff[j] = tau + j;
    c.kp[j] = 10.0;
    c.kd[j] = 1.0;
  }
  return c;
}

// Each millisecond for 2 s: the real robot interface's state, then right after it a 1000-joint
// state and a valid-looking state of another participant numbered from 2^62, so that without
// filtering the keep-last slot would always hold a rejected sample when the client takes. The
// client must keep the real stream fresh: no "silent" episode, every hostile sample refused on
// arrival and counted.
TEST(AdversarialStreams, RejectedStatesNeverDisplaceTheRealStream) {
  constexpr int kDomain = 210;
  SteadyClock clock;
  test::LogCapture log;
  Participant server(kDomain);
  DdsRobotClient client(server, "adv_state", kJoints, clock);
  Participant robot(kDomain);
  Participant hostile(kDomain);
  Topic<tether_RobotState> robot_topic(robot, "adv_state");
  Topic<tether_RobotState> hostile_topic(hostile, "adv_state");
  Writer<tether_RobotState> real(robot, robot_topic);
  Writer<tether_RobotState> flood(hostile, hostile_topic);
  ASSERT_TRUE(waitFor([&] { return real.matchedReaders() > 0 && flood.matchedReaders() > 0; }, 5));

  std::uint64_t seq = 0;
  RobotStateSample s;
  ASSERT_TRUE(waitFor(
      [&] {
        real.write(realState(++seq, clock.now()));
        return client.latestState(s);
      },
      5));
  const std::uint64_t accepted_before = client.statesAccepted();
  EXPECT_EQ(client.statesRejected(), 0u);

  std::atomic<bool> done{false};
  std::uint64_t hostile_sent = 0;
  std::thread peers([&] {
    const TimeNs start = clock.now();
    tether_RobotState wide = realState(0, 0);
    wide.num_joints = 1000;
    std::uint64_t forged = std::uint64_t{1} << 62;
    for (int k = 1; k <= 2000; ++k) {
      const TimeNs tick = start + k * 1'000'000;
      real.write(realState(++seq, clock.now()));
      wide.seq = seq + 1;
      wide.stamp_ns = clock.now();
      flood.write(wide);
      flood.write(realState(++forged, clock.now()));
      hostile_sent += 2;
      clock.sleepUntil(tick);
    }
    done.store(true);
  });
  TimeNs max_age = 0;
  int silent_episodes = 0;
  bool silent = false;
  while (!done.load()) {
    client.latestState(s);
    const TimeNs age = client.newestStateAge();
    max_age = std::max(max_age, age);
    if (age > kStateTimeout && !silent) ++silent_episodes;
    silent = age > kStateTimeout;
    EXPECT_EQ(s.numJoints(), kJoints);
    EXPECT_LT(s.seq, std::uint64_t{1} << 62);
    clock.sleepUntil(clock.now() + 1'000'000);
  }
  peers.join();
  ASSERT_TRUE(waitFor(
      [&] {
        client.latestState(s);
        return client.wrongJointCount() + client.foreignStates() == hostile_sent;
      },
      2));
  std::printf(
      "states: %llu hostile sent, %llu refused (%llu wrong joint count, %llu other "
      "writer), %llu real accepted, newest state at most %.1f ms old, %d silent\n",
      static_cast<unsigned long long>(hostile_sent),
      static_cast<unsigned long long>(client.statesRejected()),
      static_cast<unsigned long long>(client.wrongJointCount()),
      static_cast<unsigned long long>(client.foreignStates()),
      static_cast<unsigned long long>(client.statesAccepted() - accepted_before),
      nsToSeconds(max_age) * 1e3, silent_episodes);
  EXPECT_EQ(hostile_sent, 4000u);
  // Local delivery: nothing lost on the way. The real stream's own rejects (stale on a machine
  // too slow to take it in time, e.g. a sanitizer build) come on top.
  EXPECT_GE(client.statesRejected(), hostile_sent);
  EXPECT_EQ(client.wrongJointCount(), 2000u);
  EXPECT_EQ(client.foreignStates(), 2000u);
  EXPECT_EQ(silent_episodes, 0);
  EXPECT_LE(max_age, kStateTimeout);
  EXPECT_GT(client.statesAccepted() - accepted_before, 100u);
  EXPECT_EQ(client.stateBinding().boundParticipant(), participantGuid(robot));
  EXPECT_EQ(client.stateBinding().binds(), 1u);
  ASSERT_EQ(client.stateBinding().refusedParticipantCount(), 1u);
  EXPECT_EQ(client.stateBinding().refusedParticipant(0), participantGuid(hostile));
  EXPECT_EQ(log.linesWith("refusing samples of participant " + participantGuid(hostile).str(),
                          spdlog::level::warn)
                .size(),
            1u);
}

// A robot_server-like command writer drives; a hostile participant writes zero-torque commands
// numbered 2^62, 2^62 + 1, ... right after each of them. sim_robot's interface accepts none of the
// hostile ones. When the bound server goes, a restarted one (numbering from 1 again) drives.
TEST(AdversarialStreams, CommandsOnlyFromTheBoundRobotServer) {
  constexpr int kDomain = 211;
  SteadyClock clock;
  test::LogCapture log;
  DdsRobotInterface sim(kDomain, "adv_cmd", kJoints, clock);
  auto server = std::make_unique<Participant>(kDomain);
  auto server_topic = std::make_unique<Topic<tether_JointCommand>>(*server, "adv_cmd");
  auto server_writer = std::make_unique<Writer<tether_JointCommand>>(*server, *server_topic);
  Participant hostile(kDomain);
  Topic<tether_JointCommand> hostile_topic(hostile, "adv_cmd");
  Writer<tether_JointCommand> forger(hostile, hostile_topic);
  ASSERT_TRUE(waitFor(
      [&] { return server_writer->matchedReaders() > 0 && forger.matchedReaders() > 0; }, 5));
  std::uint64_t seq = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        server_writer->write(command(++seq, clock.now(), 1.0));
        return sim.poll(kNsPerSecond);
      },
      5));
  const Guid server_guid = participantGuid(*server);

  constexpr int kRounds = 500;
  std::uint64_t forged = std::uint64_t{1} << 62;
  std::uint64_t hostile_accepted = 0;
  for (int k = 0; k < kRounds; ++k) {
    server_writer->write(command(++seq, clock.now(), 1.0));
    forger.write(command(++forged, clock.now(), 0.0));  // zero torque: the robot would fall
    forger.write(command(++forged, clock.now(), -1.0));
    sim.poll(kNsPerSecond);
    if (sim.command().seq >= (std::uint64_t{1} << 62) || sim.command().tau_ff(0) != 1.0) {
      ++hostile_accepted;
    }
    clock.sleepUntil(clock.now() + 1'000'000);
  }
  ASSERT_TRUE(waitFor(
      [&] {
        sim.poll(kNsPerSecond);
        return sim.foreignCommands() == 2u * kRounds;
      },
      2));
  std::printf(
      "commands: %d hostile sent, %llu refused as another participant's, %llu accepted "
      "from it; applied seq %llu tau_ff[0] %.1f\n",
      2 * kRounds, static_cast<unsigned long long>(sim.foreignCommands()),
      static_cast<unsigned long long>(hostile_accepted),
      static_cast<unsigned long long>(sim.command().seq), sim.command().tau_ff(0));
  EXPECT_EQ(hostile_accepted, 0u);
  EXPECT_EQ(sim.foreignCommands(), 2u * kRounds);
  EXPECT_EQ(sim.command().seq, seq);
  EXPECT_EQ(sim.command().tau_ff(0), 1.0);
  EXPECT_EQ(sim.commandBinding().boundParticipant(), server_guid);
  ASSERT_EQ(sim.commandBinding().refusedParticipantCount(), 1u);
  EXPECT_EQ(sim.commandBinding().refusedParticipant(0), participantGuid(hostile));
  EXPECT_EQ(log.linesWith("refusing samples of participant " + participantGuid(hostile).str(),
                          spdlog::level::warn)
                .size(),
            1u);

  // The server goes (its writer deleted: unmatched, not alive); a restarted one numbers from 1.
  server_writer.reset();
  server_topic.reset();
  server.reset();
  ASSERT_TRUE(waitFor([&] { return sim.commandBinding().bound() == 0; }, 5));
  Participant restarted(kDomain);
  Topic<tether_JointCommand> restarted_topic(restarted, "adv_cmd");
  Writer<tether_JointCommand> restarted_writer(restarted, restarted_topic);
  ASSERT_TRUE(waitFor([&] { return restarted_writer.matchedReaders() > 0; }, 5));
  std::uint64_t seq2 = 0;
  ASSERT_TRUE(waitFor(
      [&] {
        restarted_writer.write(command(++seq2, clock.now(), 2.0));
        sim.poll(kNsPerSecond);
        return sim.command().tau_ff(0) == 2.0;
      },
      5));
  EXPECT_LE(sim.command().seq, seq2);
  // The forger still gets nothing through.
  const std::uint64_t foreign_before = sim.foreignCommands();
  for (int k = 0; k < 50; ++k) {
    restarted_writer.write(command(++seq2, clock.now(), 2.0));
    forger.write(command(++forged, clock.now(), 0.0));
    sim.poll(kNsPerSecond);
    EXPECT_EQ(sim.command().tau_ff(0), 2.0);
    clock.sleepUntil(clock.now() + 1'000'000);
  }
  ASSERT_TRUE(waitFor(
      [&] {
        sim.poll(kNsPerSecond);
        return sim.foreignCommands() == foreign_before + 50;
      },
      2));
  EXPECT_EQ(sim.commandBinding().boundParticipant(), participantGuid(restarted));
  EXPECT_EQ(sim.commandBinding().binds(), 2u);
  EXPECT_EQ(sim.command().seq, seq2);
}

/// Redirects this process's stderr (fd 2) to a file while it lives.
class StderrToFile {
 public:
  explicit StderrToFile(const std::string& path) : path_(path) {
    std::fflush(stderr);
    saved_ = dup(STDERR_FILENO);
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  ~StderrToFile() {
    std::fflush(stderr);
    dup2(saved_, STDERR_FILENO);
    close(saved_);
  }
  long bytes() const {
    std::fflush(stderr);
    struct stat st {};
    return stat(path_.c_str(), &st) == 0 ? static_cast<long>(st.st_size) : -1;
  }

 private:
  std::string path_;
  int saved_ = -1;
};

// A peer in another process floods 3 samples per millisecond that fail deserialisation (a bounded
// string beyond its bound: one Cyclone warning each) next to a valid 1 kHz stream on the same
// topic, for 3 s. stderr grows by less than 5 kB/s, and the valid samples arrive.
TEST(AdversarialStreams, MalformedFloodGrowsTheLogByAFewKilobytesPerSecond) {
  constexpr int kDomain = 212;
  constexpr double kSeconds = 3.0;
  constexpr int kFloodPerMs = 3;
  // Run with CYCLONEDDS_URI set too (test/server/CMakeLists.txt): the user's configuration.
  const char* users = std::getenv("CYCLONEDDS_URI");
  std::printf("Cyclone configuration: %s\n", users ? users : "Tether's (CYCLONEDDS_URI not set)");
  Participant victim(kDomain);
  StreamQos qos;
  qos.reliable = false;
  qos.transient_local = false;
  qos.depth = 1;
  Topic<tether_EmergencyStop> topic(victim, "tether/adv_log/estop", qos);
  std::atomic<std::uint64_t> valid{0};  // outlives the reader whose callback counts in it
  Reader<tether_EmergencyStop> reader(victim, topic);
  reader.onData([&](const tether_EmergencyStop& s, const dds_sample_info_t&) {
    if (std::string(s.source) == "real") valid.fetch_add(1);
  });
  const CycloneLogCounts before = cycloneLogCounts();
  const std::string out = ::testing::TempDir() + "adv_log_peer.out";
  const std::string err = ::testing::TempDir() + "adv_log_stderr.txt";
  long log_bytes = 0;
  int exit_code = -2;
  TimeNs flood_ns = 0;
  {
    StderrToFile capture(err);
    SteadyClock clock;
    const TimeNs start = clock.now();
    test::ChildProcess peer(
        {TETHER_HOSTILE_PEER_EXE, std::to_string(kDomain), std::to_string(kSeconds),
         std::to_string(kFloodPerMs), "--valid", "estop:tether/adv_log/estop"},
        false, out);
    exit_code = peer.wait(kSeconds + 20.0);
    flood_ns = clock.now() - start;
    log_bytes = capture.bytes();
  }
  ASSERT_EQ(exit_code, 0) << "the hostile peer failed; its output: " << out;
  unsigned long long valid_sent = 0;
  unsigned long long malformed_sent = 0;
  {
    std::FILE* f = std::fopen(out.c_str(), "r");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(std::fscanf(f, "valid %llu malformed %llu", &valid_sent, &malformed_sent), 2);
    std::fclose(f);
  }
  const CycloneLogCounts after = cycloneLogCounts();
  const std::uint64_t cyclone_lines =
      (after.forwarded - before.forwarded) + (after.suppressed - before.suppressed);
  // The peer's run, from its start to its exit (matching included): the log's rate over it.
  const double rate = static_cast<double>(log_bytes) / nsToSeconds(flood_ns);
  std::printf(
      "log flood: %llu malformed and %llu valid sent in %.1f s; Cyclone logged %llu lines "
      "(%llu forwarded, %llu suppressed); stderr grew %ld bytes (%.0f B/s); %llu valid "
      "received\n",
      malformed_sent, valid_sent, kSeconds, static_cast<unsigned long long>(cyclone_lines),
      static_cast<unsigned long long>(after.forwarded - before.forwarded),
      static_cast<unsigned long long>(after.suppressed - before.suppressed), log_bytes, rate,
      static_cast<unsigned long long>(valid.load()));
  EXPECT_EQ(malformed_sent, static_cast<unsigned long long>(kSeconds * 1000 * kFloodPerMs));
  // Most of the flood reached Cyclone (one warning per malformed sample; best effort on loopback
  // may drop a few).
  EXPECT_GT(cyclone_lines, malformed_sent / 2);
  EXPECT_LT(rate, 5000.0);
  EXPECT_GT(valid.load(), valid_sent * 9 / 10);
}

}  // namespace
}  // namespace tether
