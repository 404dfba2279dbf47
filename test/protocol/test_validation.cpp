// Validation: each bad kind of sample is rejected with its own counter, at the exact limits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "protocol/sequence_tracker.hpp"
#include "protocol/validation.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

tether_TeleopTarget goodTarget(std::uint64_t seq, TimeNs stamp) {
  tether_TeleopTarget t{};
  t.seq = seq;
  t.stamp_ns = stamp;
  t.frame = tether_FRAME_WORLD;
  t.x_d[0] = 0.6;
  t.x_d[2] = 0.9;
  t.v_d[1] = 0.2;
  return t;
}

TEST(ProtocolValidation, EachBadKindHasItsCounter) {
  TargetValidator v("target");
  const TimeNs now = 10'000 * kMs;
  EXPECT_TRUE(v.accept(goodTarget(1, now - kMs), now));

  auto nan = goodTarget(2, now);
  nan.v_d[2] = kNaN;
  EXPECT_EQ(v.check(nan, now), RejectReason::kNotANumber);

  auto inf = goodTarget(3, now);
  inf.x_d[1] = -kInf;
  EXPECT_EQ(v.check(inf, now), RejectReason::kInfinite);

  auto far = goodTarget(4, now);
  far.x_d[0] = 20.0;  // |x_d| = sqrt(400 + 0.81) > 20 m
  EXPECT_EQ(v.check(far, now), RejectReason::kOutOfBounds);

  EXPECT_EQ(v.check(goodTarget(5, now - 200 * kMs - 1), now), RejectReason::kStale);
  EXPECT_EQ(v.check(goodTarget(6, now + 5 * kMs + 1), now), RejectReason::kFuture);
  EXPECT_TRUE(v.accept(goodTarget(8, now), now));
  EXPECT_EQ(v.check(goodTarget(8, now), now), RejectReason::kDuplicate);
  EXPECT_EQ(v.check(goodTarget(7, now), now), RejectReason::kReordered);  // late, never seen
  EXPECT_EQ(v.check(goodTarget(7, now), now), RejectReason::kDuplicate);  // now it was seen
  EXPECT_EQ(v.check(goodTarget(1, now), now), RejectReason::kDuplicate);

  const RejectCounts& r = v.rejects();
  EXPECT_EQ(r[RejectReason::kNotANumber], 1u);
  EXPECT_EQ(r[RejectReason::kInfinite], 1u);
  EXPECT_EQ(r[RejectReason::kOutOfBounds], 1u);
  EXPECT_EQ(r[RejectReason::kStale], 1u);
  EXPECT_EQ(r[RejectReason::kFuture], 1u);
  EXPECT_EQ(r[RejectReason::kDuplicate], 3u);
  EXPECT_EQ(r[RejectReason::kReordered], 1u);
  EXPECT_EQ(r.total(), 9u);
  EXPECT_EQ(v.accepted(), 2u);

  tether_RejectCounters wire{};
  r.toWire(wire);
  EXPECT_EQ(wire.not_a_number, 1u);
  EXPECT_EQ(wire.infinite, 1u);
  EXPECT_EQ(wire.out_of_bounds, 1u);
  EXPECT_EQ(wire.stale, 1u);
  EXPECT_EQ(wire.future, 1u);
  EXPECT_EQ(wire.duplicate, 3u);
  EXPECT_EQ(wire.reordered, 1u);
}

TEST(ProtocolValidation, LimitsAreInclusive) {
  TargetValidator v("target");
  const TimeNs now = 10'000 * kMs;
  EXPECT_TRUE(v.accept(goodTarget(1, now - 200 * kMs), now));  // exactly max_age old
  EXPECT_TRUE(v.accept(goodTarget(2, now + 5 * kMs), now));    // exactly max_future ahead
  auto edge = goodTarget(3, now);
  edge.x_d[0] = 0.0;
  edge.x_d[1] = 0.0;
  edge.x_d[2] = 20.0;
  edge.v_d[1] = 5.0;
  EXPECT_TRUE(v.accept(edge, now));
  edge.seq = 4;
  edge.v_d[1] = std::nextafter(5.0, 6.0);
  EXPECT_EQ(v.check(edge, now), RejectReason::kOutOfBounds);
}

TEST(ProtocolValidation, OptionalFieldsCheckedOnlyWhenFlagged) {
  TargetValidator v("target");
  const TimeNs now = 1000 * kMs;
  auto t = goodTarget(1, now);
  t.omega_d[0] = kNaN;  // unused: has_orientation is false
  t.a_d[2] = kInf;      // unused: has_acceleration is false
  EXPECT_TRUE(v.accept(t, now));

  t.seq = 2;
  t.has_orientation = true;
  t.orientation_d[0] = 1.0;
  EXPECT_EQ(v.check(t, now), RejectReason::kNotANumber);

  t.seq = 3;
  t.omega_d[0] = 0.0;
  t.orientation_d[0] = 0.99;  // not a unit quaternion
  EXPECT_EQ(v.check(t, now), RejectReason::kOutOfBounds);

  t.seq = 4;
  t.orientation_d[0] = 1.0;
  t.has_acceleration = true;
  EXPECT_EQ(v.check(t, now), RejectReason::kInfinite);

  t.seq = 5;
  t.a_d[2] = 1.0;
  EXPECT_TRUE(v.accept(t, now));
  EXPECT_EQ(v.accepted(), 2u);
}

TEST(ProtocolValidation, NanOutranksInfAndBounds) {
  tether_WrenchFeedback w{};
  w.force_world[0] = 1e9;  // out of bounds
  w.torque_world[1] = kInf;
  w.torque_world[2] = kNaN;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), RejectReason::kNotANumber);
  w.torque_world[2] = 0.0;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), RejectReason::kInfinite);
  w.torque_world[1] = 0.0;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), RejectReason::kOutOfBounds);
  w.force_world[0] = 2000.0;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), std::nullopt);
  // The rotational passivity energy is checked as the translational.
  w.energy_rot_in[1] = kNaN;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), RejectReason::kNotANumber);
  w.energy_rot_in[1] = -1.0;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), RejectReason::kOutOfBounds);
  w.energy_rot_in[1] = 0.0;
  w.energy_rot_out[0] = kInf;
  EXPECT_EQ(checkContent(w, WrenchLimits{}), RejectReason::kInfinite);
}

TEST(ProtocolValidation, JointArraysBeyondNumJointsIgnored) {
  tether_JointCommand c{};
  c.num_joints = 3;
  c.tau_ff[5] = kNaN;  // beyond num_joints
  EXPECT_EQ(checkContent(c, JointCommandLimits{}), std::nullopt);
  c.kd[2] = -1.0;  // negative gain
  EXPECT_EQ(checkContent(c, JointCommandLimits{}), RejectReason::kOutOfBounds);
  c.kd[2] = 1.0;
  c.num_joints = tether_MAX_JOINTS + 1;
  EXPECT_EQ(checkContent(c, JointCommandLimits{}), RejectReason::kOutOfBounds);
}

TEST(ProtocolValidation, SenderRestartIsAcceptedAfterTheWindow) {
  TargetValidator v("target");
  const TimeNs now = 1000 * kMs;
  EXPECT_TRUE(v.accept(goodTarget(5000, now), now));
  EXPECT_EQ(v.check(goodTarget(5000 - SequenceTracker::kWindow + 1, now), now),
            RejectReason::kReordered);
  EXPECT_TRUE(v.accept(goodTarget(1, now), now));  // 4999 below: a restart
  EXPECT_EQ(v.restarts(), 1u);
  EXPECT_TRUE(v.accept(goodTarget(2, now), now));
  EXPECT_EQ(v.check(goodTarget(1, now), now), RejectReason::kDuplicate);
}

// A forward jump beyond kMaxJump is a restart too (before: a gap of 2^62 numbers, accepted).
TEST(ProtocolSequenceTracker, AJumpBeyondTheBoundIsARestart) {
  SequenceTracker s;
  using K = SequenceTracker::Kind;
  EXPECT_EQ(s.observe(100).kind, K::kFirst);
  const auto gap = s.observe(100 + SequenceTracker::kMaxJump);  // kMaxJump - 1 missing: a gap
  EXPECT_EQ(gap.kind, K::kGap);
  EXPECT_EQ(gap.gap, SequenceTracker::kMaxJump - 1);
  const auto jump = s.classify(100 + 2 * SequenceTracker::kMaxJump + 1);
  EXPECT_EQ(jump.kind, K::kRestart);
  EXPECT_TRUE(jump.forward);
  EXPECT_EQ(s.highest(), 100 + SequenceTracker::kMaxJump);  // classify() records nothing
  EXPECT_FALSE(s.observe(1).forward);
  // The numbering from before the restart is kept: it continues, and goes back to it.
  EXPECT_TRUE(s.continuesBeforeRestart(101 + SequenceTracker::kMaxJump));
  EXPECT_FALSE(s.continuesBeforeRestart(100 + SequenceTracker::kMaxJump));
  s.resumeBeforeRestart(101 + SequenceTracker::kMaxJump);
  EXPECT_EQ(s.highest(), 101 + SequenceTracker::kMaxJump);
  EXPECT_EQ(s.observe(100 + SequenceTracker::kMaxJump).kind, K::kDuplicate);  // its bits are back
  EXPECT_FALSE(s.continuesBeforeRestart(102 + SequenceTracker::kMaxJump));
}

// A genuine restart (fresh stamps, none within the hold-off) is accepted; within the hold-off a
// second one is refused (reordered when below, out_of_bounds when above), and once it has passed
// accepted. A sample continuing the numbering from before the last restart goes back to it.
TEST(ProtocolValidation, RestartsWithinTheHoldOffAreRefused) {
  constexpr std::uint64_t kForged = std::uint64_t{1} << 62;
  TargetValidator v("target");
  TimeNs now = 1000 * kMs;
  EXPECT_TRUE(v.accept(goodTarget(5000, now), now));
  EXPECT_TRUE(v.accept(goodTarget(1, now), now));  // a restart
  EXPECT_EQ(v.restarts(), 1u);
  for (std::uint64_t q = 2; q <= 3000; ++q) ASSERT_TRUE(v.accept(goodTarget(q, now), now));
  now += 500 * kMs;
  EXPECT_EQ(v.check(goodTarget(2990, now), now), RejectReason::kDuplicate);
  EXPECT_EQ(v.check(goodTarget(1, now), now), RejectReason::kReordered);  // 2999 below
  EXPECT_EQ(v.check(goodTarget(kForged, now), now), RejectReason::kOutOfBounds);
  EXPECT_EQ(v.restartsRefused(), 2u);
  EXPECT_EQ(v.restarts(), 1u);
  EXPECT_EQ(v.rejects()[RejectReason::kOutOfBounds], 1u);
  EXPECT_TRUE(v.accept(goodTarget(3001, now), now));  // the numbering continues
  now += 500 * kMs;                                   // 1 s after the restart
  EXPECT_TRUE(v.accept(goodTarget(kForged, now), now));
  EXPECT_EQ(v.restarts(), 2u);
  now += 10 * kMs;
  EXPECT_TRUE(v.accept(goodTarget(kForged + 1, now), now));
  // 3002 continues the numbering before that restart: the old sender lives, back to it.
  EXPECT_TRUE(v.accept(goodTarget(3002, now), now));
  EXPECT_EQ(v.restartsRevoked(), 1u);
  EXPECT_EQ(v.check(goodTarget(3001, now), now), RejectReason::kDuplicate);
  EXPECT_EQ(v.check(goodTarget(kForged + 2, now), now), RejectReason::kOutOfBounds);
  EXPECT_EQ(v.restartsRefused(), 3u);
  EXPECT_TRUE(v.accept(goodTarget(3003, now), now));
}

// A sender alternating seq 2^64-1 with the numbers of a live 1 kHz stream, for 5.5 s: at most one
// of its samples per hold-off is accepted (as a restart, at once revoked by the live stream), and
// every sample of the live stream is accepted. Before the policy every 2^64-1 was a restart and
// the live stream's next sample another: both streams accepted throughout. The same with the
// intruder first.
TEST(ProtocolValidation, AnAlternatingMaxSequenceSenderGetsOneSamplePerHoldOff) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  for (const bool intruder_first : {false, true}) {
    SCOPED_TRACE(intruder_first ? "intruder first" : "live stream first");
    TargetValidator v("target");
    TimeNs now = 1000 * kMs;
    std::uint64_t live_accepted = 0;
    std::uint64_t max_accepted = 0;
    constexpr int kTicks = 5500;
    if (intruder_first) max_accepted += v.accept(goodTarget(kMax, now), now) ? 1 : 0;
    for (int k = 1; k <= kTicks; ++k) {
      now += kMs;
      live_accepted += v.accept(goodTarget(1000 + k, now), now) ? 1 : 0;
      max_accepted += v.accept(goodTarget(kMax, now), now) ? 1 : 0;
    }
    std::printf(
        "alternating 2^64-1 over %.1f s (%s): %llu of %d live samples accepted, %llu of "
        "%d intruder samples; restarts %llu accepted, %llu refused, %llu revoked\n",
        kTicks * 1e-3, intruder_first ? "intruder first" : "live first",
        static_cast<unsigned long long>(live_accepted), kTicks,
        static_cast<unsigned long long>(max_accepted), kTicks,
        static_cast<unsigned long long>(v.restarts()),
        static_cast<unsigned long long>(v.restartsRefused()),
        static_cast<unsigned long long>(v.restartsRevoked()));
    // 5.5 s of 1 s hold-offs: 6 restarts at most (with the intruder first, its first sample is
    // no restart and the live stream's first is one).
    EXPECT_EQ(live_accepted, static_cast<std::uint64_t>(kTicks));
    EXPECT_LE(max_accepted, 6u);
    EXPECT_GE(max_accepted, 5u);  // one per hold-off: the policy is no stricter than stated
    EXPECT_LE(v.restarts(), 6u);
    EXPECT_EQ(v.rejects().total(),
              2u * kTicks + (intruder_first ? 1 : 0) - live_accepted - max_accepted);
  }
}

TEST(ProtocolSequenceTracker, ClassifiesGapsLateDuplicatesAndRestarts) {
  SequenceTracker s;
  using K = SequenceTracker::Kind;
  EXPECT_EQ(s.observe(10).kind, K::kFirst);
  EXPECT_EQ(s.observe(11).kind, K::kNext);
  const auto gap = s.observe(2000);
  EXPECT_EQ(gap.kind, K::kGap);
  EXPECT_EQ(gap.gap, 1988u);
  EXPECT_EQ(s.observe(1500).kind, K::kLate);
  EXPECT_EQ(s.observe(1500).kind, K::kDuplicate);
  EXPECT_EQ(s.observe(2000).kind, K::kDuplicate);
  EXPECT_EQ(s.observe(1024 + 977).kind, K::kNext);  // 2001
  // 2001 - 977 = 1024 below: outside the window, so a restart.
  EXPECT_EQ(s.observe(977).kind, K::kRestart);
  EXPECT_EQ(s.highest(), 977u);
}

TEST(ProtocolSequenceTracker, SlidingWindowForgetsReusedSlots) {
  SequenceTracker s;
  using K = SequenceTracker::Kind;
  for (std::uint64_t q = 1; q <= 5; ++q) s.observe(q);
  EXPECT_EQ(s.observe(1026).kind, K::kGap);   // 6..1025 missing; slot of 1025 is the slot of 1
  EXPECT_EQ(s.observe(1025).kind, K::kLate);  // a stale bit from seq 1 would call it a duplicate
  EXPECT_EQ(s.observe(1025).kind, K::kDuplicate);
  EXPECT_EQ(s.observe(1024).kind, K::kLate);
}

}  // namespace
}  // namespace tether
