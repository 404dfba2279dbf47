// Listener events: a target writer in another process sends, falls silent (deadline missed while
// it is still alive), then dies without cleaning up (liveliness lost when its lease runs out).
#include <gtest/gtest.h>

#include <vector>

#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/peer.hpp"

namespace tether {
namespace {

constexpr dds_domainid_t kDomain = 172;

struct Observed {
  StreamEvent event;
  bool sender_running;  // when this process took the event
};

TEST(ProtocolStreamEvents, DeadlineAndLivelinessFireWhenTheWriterStops) {
  useTetherDdsConfig();
  SteadyClock clock;
  Participant participant(kDomain);
  Topic<tether_TeleopTarget> topic(participant, "sim");
  const TimeNs deadline = topic.qos().deadline;
  ASSERT_EQ(deadline, 10'000'000);  // 10 periods of 1 ms
  EventQueue events;
  Reader<tether_TeleopTarget> reader(participant, topic, &events);

  // Sends 1 s at 1 kHz once it sees this reader, stays silent but alive for 3 s, then _exit()s.
  test::ChildProcess sender({TETHER_PEER_EXE, "send", "--domain", std::to_string(kDomain),
                             "--seconds", "1", "--pause", "3", "--exit", "crash"});
  std::vector<Observed> observed;
  std::uint64_t samples = 0;
  std::uint64_t last_seq = 0;
  TimeNs last_sample_at = 0;
  TimeNs exited_at = 0;
  tether_TeleopTarget t{};
  const TimeNs end = clock.now() + 60 * kNsPerSecond;
  bool lost_after_exit = false;
  StreamEvent lost;
  while (clock.now() < end && !lost_after_exit) {
    while (reader.takeLatest(t)) {
      ++samples;
      last_seq = t.seq;
      last_sample_at = clock.now();
    }
    const bool running = sender.running();
    if (!running && exited_at == 0) exited_at = clock.now();
    StreamEvent e;
    while (events.poll(e)) {
      observed.push_back({e, running});
      if (!lost_after_exit && e.writerLost() && !running) {
        lost_after_exit = true;
        lost = e;
      }
    }
    clock.sleepUntil(clock.now() + 2'000'000);
  }
  ASSERT_GT(samples, 0u) << "no sample from the sender";
  EXPECT_LE(last_seq, 1000u);  // 1 s at 1 kHz
  EXPECT_GE(last_seq, 900u);
  ASSERT_NE(exited_at, 0) << "the sender did not exit";

  bool alive = false, silent_deadline = false;
  std::uint32_t last_total = 0;
  for (const Observed& o : observed) {
    const StreamEvent& e = o.event;
    EXPECT_STREQ(e.topic, "tether/sim/target_v4");
    if (e.kind == StreamEvent::Kind::kLivelinessChanged && e.alive_change > 0) alive = true;
    if (e.kind == StreamEvent::Kind::kDeadlineMissed) {
      EXPECT_GT(e.total_count, last_total);  // a running count of misses
      last_total = e.total_count;
      // A miss after the last sample, while the writer was still alive: silence, not death.
      if (e.time > last_sample_at && o.sender_running) silent_deadline = true;
    }
  }
  EXPECT_TRUE(alive) << "no liveliness event when the writer appeared";
  EXPECT_TRUE(silent_deadline) << "no deadline-missed event during the writer's silence";
  ASSERT_TRUE(lost_after_exit) << "no liveliness-lost event within 60 s of the writer's death";
  EXPECT_EQ(lost.alive_count, 0);
  EXPECT_EQ(lost.alive_change, -1);
  EXPECT_EQ(lost.not_alive_count, 1);  // its lease ran out: known but not alive (not deleted)
  EXPECT_EQ(lost.not_alive_change, 1);
  std::printf(
      "events: %zu (last deadline total %u), liveliness lost %.3f s after the exit was seen, "
      "not_alive_count %d\n",
      observed.size(), last_total, nsToSeconds(lost.time - exited_at), lost.not_alive_count);
  EXPECT_EQ(sender.wait(5.0), 0);
}

}  // namespace
}  // namespace tether
