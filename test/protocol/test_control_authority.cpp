// The control-authority arbiter on its own: who holds control after each request, liveliness
// change, grant and timeout, and the exact counts of accepted and rejected targets.
#include <gtest/gtest.h>

#include <cstring>

#include "protocol/control_authority.hpp"

namespace tether {
namespace {

Guid guid(std::uint8_t n) {
  Guid g;
  for (std::uint8_t i = 0; i < 12; ++i) g.v[i] = static_cast<std::uint8_t>(n + i);
  g.v[15] = 0xc1;  // participant entity id
  return g;
}

constexpr dds_instance_handle_t kA1 = 0x1001, kA2 = 0x1002, kB1 = 0x2001;
constexpr TimeNs kMs = 1'000'000;

TEST(ControlAuthority, SecondOperatorIsDeniedUntilTheFirstReleases) {
  ControlAuthority authority;
  const Guid a = guid(1), b = guid(2);
  EXPECT_FALSE(authority.state().held);
  EXPECT_FALSE(authority.acceptTarget(kA1));  // unknown writer, nobody holds control
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kB1, b, 0);
  EXPECT_FALSE(authority.acceptTarget(kA1));  // known, but nobody holds control

  EXPECT_EQ(authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1 * kMs),
            ControlOutcome::kGranted);
  EXPECT_EQ(authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 2 * kMs),
            ControlOutcome::kAlreadyHeld);
  EXPECT_EQ(authority.request(b, "op_b", tether_CONTROL_ACQUIRE, 3 * kMs), ControlOutcome::kDenied);
  EXPECT_EQ(authority.request(b, "op_b", tether_CONTROL_RELEASE, 4 * kMs),
            ControlOutcome::kNotHolder);
  ControlState s = authority.state();
  EXPECT_TRUE(s.held);
  EXPECT_EQ(s.holder, "op_a");
  EXPECT_EQ(s.holder_participant, a);
  EXPECT_EQ(s.change, ControlChange::kAcquired);
  EXPECT_EQ(s.denied_requests, 1u);

  for (int i = 0; i < 7; ++i) EXPECT_TRUE(authority.acceptTarget(kA1));
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(authority.acceptTarget(kB1));
  s = authority.state();
  EXPECT_EQ(s.accepted_targets, 7u);
  EXPECT_EQ(s.rejected_targets, 5u + 2u);  // and the two before anyone held control

  EXPECT_EQ(authority.request(a, "op_a", tether_CONTROL_RELEASE, 5 * kMs),
            ControlOutcome::kReleased);
  s = authority.state();
  EXPECT_FALSE(s.held);
  EXPECT_EQ(s.change, ControlChange::kReleased);
  EXPECT_TRUE(s.holder.empty());
  EXPECT_TRUE(s.holder_participant.isNil());
  EXPECT_FALSE(authority.acceptTarget(kA1));

  EXPECT_EQ(authority.request(b, "op_b", tether_CONTROL_ACQUIRE, 6 * kMs),
            ControlOutcome::kGranted);
  EXPECT_TRUE(authority.acceptTarget(kB1));
  EXPECT_FALSE(authority.acceptTarget(kA1));
  EXPECT_EQ(authority.state().holder, "op_b");
}

TEST(ControlAuthority, ControlIsLostWhenTheHoldersLastTargetWriterIsLost) {
  ControlAuthority authority;
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kA2, a, 0);
  authority.writerAlive(kB1, b, 0);
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1 * kMs);
  const std::uint64_t v = authority.version();
  authority.writerLost(kB1, 2 * kMs);  // someone else's writer: no change
  EXPECT_EQ(authority.version(), v);
  authority.writerLost(kA1, 3 * kMs);  // one of two: still held, through the other
  EXPECT_TRUE(authority.state().held);
  EXPECT_FALSE(authority.acceptTarget(kA1));
  EXPECT_TRUE(authority.acceptTarget(kA2));
  authority.writerLost(kA2, 4 * kMs);
  const ControlState s = authority.state();
  EXPECT_FALSE(s.held);
  EXPECT_EQ(s.change, ControlChange::kLinkLost);
  EXPECT_EQ(s.changed_at, 4 * kMs);
  EXPECT_FALSE(authority.acceptTarget(kA2));
  // The writer comes back (lease regained) within the resume window, nobody else took control:
  // the holder resumes by itself.
  authority.writerAlive(kA2, a, 5 * kMs);
  EXPECT_TRUE(authority.state().held);
  EXPECT_EQ(authority.state().change, ControlChange::kResumed);
  EXPECT_EQ(authority.state().holder, "op_a");
  EXPECT_TRUE(authority.acceptTarget(kA2));
  EXPECT_EQ(authority.request(b, "op_b", tether_CONTROL_ACQUIRE, 6 * kMs), ControlOutcome::kDenied);
}

TEST(ControlAuthority, OnlyTheHolderWhoseLinkWasLostResumesAndOnlyWithinTheWindow) {
  const Guid a = guid(1), b = guid(2);
  auto lose = [&](ControlAuthority& authority) {
    authority.writerAlive(kA1, a, 0);
    authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1 * kMs);
    authority.writerLost(kA1, 2 * kMs);
    ASSERT_EQ(authority.state().change, ControlChange::kLinkLost);
  };
  {  // Back after the window: it must ask again.
    ControlAuthority authority({.resume_window = 100 * kMs});
    lose(authority);
    authority.writerAlive(kA1, a, 2 * kMs + 101 * kMs);
    EXPECT_FALSE(authority.state().held);
    EXPECT_FALSE(authority.acceptTarget(kA1));
  }
  {  // Another operator acquired meanwhile (and released): no resume for the first.
    ControlAuthority authority;
    lose(authority);
    EXPECT_EQ(authority.request(b, "op_b", tether_CONTROL_ACQUIRE, 3 * kMs),
              ControlOutcome::kGranted);
    authority.request(b, "op_b", tether_CONTROL_RELEASE, 4 * kMs);
    authority.writerAlive(kA1, a, 5 * kMs);
    EXPECT_FALSE(authority.state().held);
    EXPECT_EQ(authority.state().change, ControlChange::kReleased);
  }
  {  // Another participant's writer coming alive resumes nobody.
    ControlAuthority authority;
    lose(authority);
    authority.writerAlive(kB1, b, 3 * kMs);
    EXPECT_FALSE(authority.state().held);
    authority.writerAlive(kA1, a, 4 * kMs);
    EXPECT_TRUE(authority.state().held);
    EXPECT_EQ(authority.state().holder_participant, a);
  }
  {  // A target from the lost writer proves it alive before any liveliness event: resumed.
    ControlAuthority authority;
    lose(authority);
    EXPECT_FALSE(authority.acceptTarget(kA1));
    authority.noteSample(kA1, 3 * kMs);
    EXPECT_EQ(authority.state().change, ControlChange::kResumed);
    EXPECT_TRUE(authority.acceptTarget(kA1));
    // A sample from another operator's writer resumes nobody and takes nothing.
    ControlAuthority other;
    lose(other);
    other.writerAlive(kB1, b, 3 * kMs);
    other.writerLost(kB1, 4 * kMs);
    other.noteSample(kB1, 5 * kMs);
    EXPECT_FALSE(other.state().held);
  }
  {  // resume_window 0: the old behaviour, ask again.
    ControlAuthority authority({.resume_window = 0});
    lose(authority);
    authority.writerAlive(kA1, a, 3 * kMs);
    EXPECT_FALSE(authority.state().held);
  }
}

TEST(ControlAuthority, AcquiringWithoutATargetStreamTimesOut) {
  ControlAuthorityConfig config;
  config.stream_timeout = 500 * kMs;
  ControlAuthority authority(config);
  const Guid a = guid(1);
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1000 * kMs);
  authority.tick(1500 * kMs);  // exactly the timeout: not yet
  EXPECT_TRUE(authority.state().held);
  authority.tick(1501 * kMs);
  EXPECT_FALSE(authority.state().held);
  EXPECT_EQ(authority.state().change, ControlChange::kLinkLost);
  // With a live stream the timeout does not apply.
  authority.writerAlive(kA1, a, 1600 * kMs);
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1700 * kMs);
  authority.tick(9000 * kMs);
  EXPECT_TRUE(authority.state().held);
}

TEST(ControlAuthority, RobotOperatorGrantsAndRevokes) {
  ControlAuthority authority;
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kB1, b, 0);
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1 * kMs);
  authority.grant(b, "op_b", 2 * kMs);
  ControlState s = authority.state();
  EXPECT_EQ(s.holder, "op_b");
  EXPECT_EQ(s.change, ControlChange::kGranted);
  EXPECT_FALSE(authority.acceptTarget(kA1));
  EXPECT_TRUE(authority.acceptTarget(kB1));
  EXPECT_EQ(authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 3 * kMs), ControlOutcome::kDenied);
  authority.revoke(4 * kMs);
  s = authority.state();
  EXPECT_FALSE(s.held);
  EXPECT_EQ(s.change, ControlChange::kRevoked);
  EXPECT_FALSE(authority.acceptTarget(kB1));
  // Each change of hands counted once in the version: acquired, granted, revoked (a denied
  // request changes nothing: the periodic grant carries its count).
  EXPECT_EQ(s.version, 3u);

  tether_ControlGrant g;
  authority.grant(a, "op_a", 5 * kMs);
  authority.state().toWire(g, 5, 77);
  EXPECT_EQ(g.seq, 5u);
  EXPECT_EQ(g.stamp_ns, 77);
  EXPECT_TRUE(g.held);
  EXPECT_STREQ(g.holder, "op_a");
  EXPECT_EQ(std::memcmp(g.holder_participant, a.v, 16), 0);
  EXPECT_EQ(g.change, tether_CONTROL_CHANGE_GRANTED);
  EXPECT_EQ(g.denied_requests, 1u);
  EXPECT_EQ(g.rejected_targets, 2u);  // kA1 after the grant, kB1 after the revocation
}

TEST(ControlAuthority, WriterTableIsBounded) {
  ControlAuthorityConfig config;
  config.max_writers = 2;
  ControlAuthority authority(config);
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kB1, b, 0);
  authority.writerLost(kB1, 1);
  authority.writerAlive(kA2, a, 2);  // evicts the dead kB1, not the live kA1
  EXPECT_TRUE(authority.knowsWriter(kA1));
  EXPECT_TRUE(authority.knowsWriter(kA2));
  EXPECT_FALSE(authority.knowsWriter(kB1));
}

TEST(ControlAuthority, ACrowdOfOtherWritersNeverEvictsTheHolders) {
  // A regression: with the table full, new writers used to push out the oldest entry, the holder's;
  // its link then looked lost and the next request won control.
  ControlAuthorityConfig config;
  config.max_writers = 4;
  ControlAuthority authority(config);
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  ASSERT_EQ(authority.request(a, "alice", tether_CONTROL_ACQUIRE, 0), ControlOutcome::kGranted);
  int denied = 0;
  for (dds_instance_handle_t w = 100; w < 148; ++w) {  // 48 writers of another participant
    authority.writerAlive(w, b, static_cast<TimeNs>(w));
    const ControlOutcome o =
        authority.request(b, "mallory", tether_CONTROL_ACQUIRE, static_cast<TimeNs>(w));
    EXPECT_TRUE(o == ControlOutcome::kDenied || o == ControlOutcome::kThrottled);
    denied += o == ControlOutcome::kDenied;
  }
  authority.tick(10 * kNsPerSecond);
  EXPECT_TRUE(authority.knowsWriter(kA1));
  EXPECT_TRUE(authority.acceptTarget(kA1));
  EXPECT_FALSE(authority.acceptTarget(147));
  const ControlState s = authority.state();
  EXPECT_TRUE(s.held);
  EXPECT_EQ(s.holder, "alice");
  // Within 48 ns the participant's burst (15) passes and is denied; the rest is throttled.
  EXPECT_EQ(denied, 15);
  EXPECT_EQ(s.denied_requests, 15u);
  EXPECT_EQ(s.throttled_requests, 33u);
  // The newest others are tracked (the oldest of them dropped), the table stays at its bound.
  EXPECT_TRUE(authority.knowsWriter(147));
  EXPECT_FALSE(authority.knowsWriter(100));
}

TEST(ControlAuthority, RequestsBeyondTheRateAreThrottledPerParticipantAndForTheCrowd) {
  ControlAuthorityConfig config;  // 5 /s with a burst of 15 each; 20 /s, burst 40 for all others
  ControlAuthority authority(config);
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  ASSERT_EQ(authority.request(a, "alice", tether_CONTROL_ACQUIRE, 0), ControlOutcome::kGranted);
  // One participant at 1 kHz for 2 s: its burst, then 5 a second (15 + 5 x 2 = 25, less one for
  // the first token at t = 1 ms: 15 + floor(5 x 1.999) = 24).
  int denied = 0, throttled = 0;
  for (int i = 1; i <= 2000; ++i) {
    const ControlOutcome o = authority.request(b, "mallory", tether_CONTROL_ACQUIRE, i * kMs);
    denied += o == ControlOutcome::kDenied;
    throttled += o == ControlOutcome::kThrottled;
  }
  EXPECT_EQ(denied, 24);
  EXPECT_EQ(throttled, 2000 - 24);
  // A crowd of 200 new participants within 1 s (each with a full burst of its own): the shared
  // budget lets through what is left of its 40 and 20 /s, no more.
  const ControlState before = authority.state();
  int crowd_denied = 0;
  for (int i = 0; i < 200; ++i) {
    Guid p = guid(static_cast<std::uint8_t>(10 + i % 200));
    p.v[13] = static_cast<std::uint8_t>(i);
    const TimeNs at = 3 * kNsPerSecond + i * 5 * kMs;  // 3.0 .. 3.995 s
    crowd_denied +=
        authority.request(p, "crowd", tether_CONTROL_ACQUIRE, at) == ControlOutcome::kDenied;
  }
  // The shared bucket is full again (40) at 3 s, and refills at 20 /s over the crowd's second:
  // 40 + 19 = 59.
  EXPECT_GE(crowd_denied, 55);
  EXPECT_LE(crowd_denied, 60);
  const ControlState s = authority.state();
  EXPECT_EQ(s.denied_requests - before.denied_requests, static_cast<std::uint64_t>(crowd_denied));
  EXPECT_EQ(s.throttled_requests - before.throttled_requests,
            static_cast<std::uint64_t>(200 - crowd_denied));
  // Through all of it the holder held control, and its release is never throttled.
  EXPECT_TRUE(s.held);
  for (int i = 0; i < 30; ++i)
    authority.request(a, "alice", tether_CONTROL_ACQUIRE, 4 * kNsPerSecond);
  EXPECT_EQ(authority.request(a, "alice", tether_CONTROL_RELEASE, 4 * kNsPerSecond),
            ControlOutcome::kReleased);
}

TEST(ControlAuthority, EveryChangeOfHandsIsAnEventEvenWithinOnePoll) {
  ControlAuthority authority;
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kB1, b, 0);
  authority.request(a, "op", tether_CONTROL_ACQUIRE, 1 * kMs);
  authority.writerLost(kA1, 2 * kMs);                           // A's link lost
  authority.request(b, "op", tether_CONTROL_ACQUIRE, 3 * kMs);  // B, under A's very name
  ControlEvent e;
  ASSERT_TRUE(authority.nextEvent(e));
  EXPECT_EQ(e.change, ControlChange::kAcquired);
  EXPECT_STREQ(e.holder, "op");
  EXPECT_EQ(e.participant, a);
  EXPECT_STREQ(e.previous, "");
  ASSERT_TRUE(authority.nextEvent(e));
  EXPECT_EQ(e.change, ControlChange::kLinkLost);
  EXPECT_FALSE(e.held);
  EXPECT_EQ(e.previous_participant, a);
  ASSERT_TRUE(authority.nextEvent(e));
  EXPECT_EQ(e.change, ControlChange::kAcquired);
  EXPECT_EQ(e.participant, b);  // the name is the same, the participant is not
  EXPECT_EQ(e.at, 3 * kMs);
  EXPECT_FALSE(authority.nextEvent(e));
  // The ring keeps the newest 16 and counts what it overwrote.
  for (int i = 0; i < 20; ++i) {
    authority.revoke(10 * kMs + i);
    authority.grant(i % 2 ? a : b, "op", 10 * kMs + i);
  }
  int events = 0;
  while (authority.nextEvent(e)) ++events;
  EXPECT_EQ(events, 16);
  EXPECT_EQ(authority.eventsLost(), 40u - 16u);
}

TEST(ControlAuthority, OnArrivalOnlyKnownWritersOfOthersAreRefused) {
  ControlAuthority authority;
  const Guid a = guid(1), b = guid(2);
  EXPECT_FALSE(authority.refuseOnArrival(kA1));  // unknown: resolved and judged after
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kB1, b, 0);
  EXPECT_TRUE(authority.refuseOnArrival(kA1));  // nobody holds control
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1 * kMs);
  EXPECT_FALSE(authority.refuseOnArrival(kA1));
  EXPECT_TRUE(authority.refuseOnArrival(kB1));
  // A's link is lost: its writer's next sample must still arrive, to resume control.
  authority.writerLost(kA1, 2 * kMs);
  EXPECT_FALSE(authority.refuseOnArrival(kA1));
  EXPECT_TRUE(authority.refuseOnArrival(kB1));
  EXPECT_EQ(authority.state().rejected_targets, 3u);  // each refusal counted as a rejected target
}

TEST(ControlAuthority, TheHolderEpochCountsNewSendersOnly) {
  ControlAuthority authority;
  const Guid a = guid(1), b = guid(2);
  authority.writerAlive(kA1, a, 0);
  authority.writerAlive(kB1, b, 0);
  std::uint64_t epoch = 99;
  authority.acceptTarget(kA1, &epoch);
  EXPECT_EQ(epoch, 0u);
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 1 * kMs);
  EXPECT_TRUE(authority.acceptTarget(kA1, &epoch));
  EXPECT_EQ(epoch, 1u);
  authority.request(a, "op_a", tether_CONTROL_RELEASE, 2 * kMs);
  authority.request(a, "op_a", tether_CONTROL_ACQUIRE, 3 * kMs);  // the same sender again
  EXPECT_TRUE(authority.acceptTarget(kA1, &epoch));
  EXPECT_EQ(epoch, 1u);
  authority.grant(b, "op_b", 4 * kMs);
  EXPECT_TRUE(authority.acceptTarget(kB1, &epoch));
  EXPECT_EQ(epoch, 2u);
  authority.grant(a, "op_a", 5 * kMs);
  EXPECT_FALSE(authority.acceptTarget(kB1, &epoch));
  EXPECT_EQ(epoch, 3u);
}

}  // namespace
}  // namespace tether
