// Validation: each bad kind of sample is rejected with its own counter, at the exact limits.
#include <gtest/gtest.h>

#include <cmath>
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
