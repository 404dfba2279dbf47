// The observer streams (observed, operator_rendered): their names and QoS (resource limits a peer
// cannot grow, also as Cyclone applies them to a reader), the rate limiter that bounds them (at
// most T * rate + 1 samples in any T seconds, the full rate for a caller that asks once a period,
// a jittered source at the same rate not halved), and the codec's checks naming the bad field.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "protocol/dds.hpp"
#include "protocol/observer_codec.hpp"
#include "protocol/rate_limiter.hpp"
#include "protocol/streams.hpp"

namespace tether {
namespace {

/// The most samples of `times` (sorted) within any window [t, t + window).
std::size_t mostInAnyWindow(const std::vector<TimeNs>& times, TimeNs window) {
  std::size_t best = 0, begin = 0;
  for (std::size_t end = 0; end < times.size(); ++end) {
    while (times[end] - times[begin] >= window) ++begin;
    best = std::max(best, end - begin + 1);
  }
  return best;
}

TEST(ObserverStreams, NamesAndQosBoundWhatAReaderHolds) {
  EXPECT_EQ(topicName("sim", Stream::kObserved), "tether/sim/observed");
  EXPECT_EQ(topicName("sim", Stream::kOperatorRendered), "tether/sim/operator_rendered");
  EXPECT_FALSE(streamCarriesWireVersion(Stream::kObserved));
  EXPECT_FALSE(streamCarriesWireVersion(Stream::kOperatorRendered));
  for (Stream stream : {Stream::kObserved, Stream::kOperatorRendered}) {
    const StreamQos qos = defaultQos(stream);
    EXPECT_FALSE(qos.reliable);
    EXPECT_FALSE(qos.transient_local);
    EXPECT_EQ(qos.depth, 1);
    EXPECT_EQ(qos.max_samples, 1);
    EXPECT_EQ(qos.max_instances, 1);
    EXPECT_EQ(qos.max_samples_per_instance, 1);
    EXPECT_EQ(qos.deadline, 0);
  }
  // The other streams keep Cyclone's defaults (unlimited).
  EXPECT_EQ(defaultQos(Stream::kState).max_samples, 0);

  // As Cyclone applies them: the reader's own QoS says one sample, one instance.
  Participant participant(231);
  Topic<tether_RobotObservation> topic(participant, "observer_qos");
  Reader<tether_RobotObservation> reader(participant, topic);
  QosPtr got(dds_create_qos(), &dds_delete_qos);
  ASSERT_EQ(dds_get_qos(reader.handle(), got.get()), DDS_RETCODE_OK);
  int32_t max_samples = 0, max_instances = 0, per_instance = 0;
  ASSERT_TRUE(dds_qget_resource_limits(got.get(), &max_samples, &max_instances, &per_instance));
  EXPECT_EQ(max_samples, 1);
  EXPECT_EQ(max_instances, 1);
  EXPECT_EQ(per_instance, 1);
  dds_history_kind_t kind{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(got.get(), &kind, &depth));
  EXPECT_EQ(kind, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  // A writer floods it: the reader holds one sample whatever was sent.
  Writer<tether_RobotObservation> writer(participant, topic);
  tether_RobotObservation o{};
  for (int k = 1; k <= 200; ++k) {
    o.seq = static_cast<std::uint64_t>(k);
    writer.write(o);
  }
  std::size_t taken = 0;
  std::uint64_t newest = 0;
  reader.takeEach([&](const tether_RobotObservation& s, const dds_sample_info_t&) {
    ++taken;
    newest = s.seq;
  });
  EXPECT_LE(taken, 1u);
  if (taken == 1) {
    EXPECT_EQ(newest, 200u);
  }
}

TEST(RateLimiter, AtMostTTimesTheRatePlusOneInAnyWindow) {
  // Asked at 1 kHz with jitter for 10 s at 50 Hz: 500 samples, never more than 51 in a second.
  std::mt19937 rng(7);
  std::uniform_int_distribution<TimeNs> jitter(0, 400'000);
  RateLimiter limit(50.0);
  std::vector<TimeNs> out;
  for (TimeNs t = 0; t < 10 * kNsPerSecond; t += 1'000'000) {
    const TimeNs now = t + jitter(rng);
    if (limit.due(now)) out.push_back(now);
  }
  EXPECT_NEAR(static_cast<double>(out.size()), 500.0, 2.0);
  EXPECT_LE(mostInAnyWindow(out, kNsPerSecond), 51u);
  EXPECT_LE(mostInAnyWindow(out, 100'000'000), 6u);  // 100 ms: 5 + 1
  // A caller late by seconds does not burst to catch up.
  const TimeNs late = out.back() + 5 * kNsPerSecond;
  int burst = 0;
  for (int k = 0; k < 100; ++k) burst += limit.due(late + k * 1000) ? 1 : 0;
  EXPECT_EQ(burst, 1);
}

TEST(RateLimiter, ASourceAtTheSameRateIsNotHalvedByItsJitter) {
  // A 100 Hz source arriving with +-1 ms of jitter through a 100 Hz limiter, the first one late:
  // the grid trails the source by one slot after the first early one, and loses one again only
  // after an arrival later than the grid by most of the jitter (a restart at it).
  std::mt19937 rng(3);
  std::uniform_int_distribution<TimeNs> jitter(-1'000'000, 1'000'000);
  RateLimiter limit(100.0);
  std::vector<TimeNs> out;
  for (int k = 0; k < 1000; ++k) {
    const TimeNs now =
        5'000'000 + static_cast<TimeNs>(k) * 10'000'000 + (k == 0 ? 900'000 : jitter(rng));
    if (limit.due(now)) out.push_back(now);
  }
  EXPECT_GE(out.size(), 980u);
  EXPECT_LE(mostInAnyWindow(out, kNsPerSecond), 101u);
  // And a 1 kHz source is held to 100 Hz.
  RateLimiter fast(100.0);
  std::vector<TimeNs> fast_out;
  for (TimeNs t = 0; t < 5 * kNsPerSecond; t += 1'000'000) {
    if (fast.due(t)) fast_out.push_back(t);
  }
  EXPECT_EQ(fast_out.size(), 500u);
  EXPECT_LE(mostInAnyWindow(fast_out, kNsPerSecond), 101u);
}

TEST(RateLimiter, ZeroIsOffAndBadArgumentsAreRefused) {
  RateLimiter off(0.0);
  EXPECT_FALSE(off.enabled());
  EXPECT_FALSE(off.due(0));
  EXPECT_FALSE(off.due(kNsPerSecond));
  EXPECT_THROW(RateLimiter(-1.0), std::invalid_argument);
  EXPECT_THROW(RateLimiter(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

tether_RobotObservation validObservation(int joints) {
  tether_RobotObservation o{};
  o.seq = 4;
  o.stamp_ns = 123;
  o.mode = tether_SERVER_MODE_RUNNING;
  o.have_state = true;
  o.num_joints = static_cast<std::uint32_t>(joints);
  for (int i = 0; i < joints; ++i) {
    o.q[i] = 0.1 * i;
    o.dq[i] = -0.01 * i;
  }
  o.base_pose_world.position[2] = 0.5;
  const double h = std::sqrt(0.5);
  o.base_pose_world.orientation[0] = h;  // 90 degrees of yaw
  o.base_pose_world.orientation[3] = h;
  o.base_twist_world[0] = 0.2;
  o.base_twist_world[5] = 0.3;
  o.ee_reference_world[0] = 0.6;
  return o;
}

TEST(ObserverCodec, AnObservationDecodesIntoTheStateAViewerDraws) {
  const tether_RobotObservation o = validObservation(18);
  RobotStateSample s;
  s.setJoints(3);
  s.tau.setConstant(5.0);
  ASSERT_FALSE(decodeState(o, RobotStateLimits{}, s).has_value());
  EXPECT_EQ(s.seq, 4u);
  EXPECT_EQ(s.stamp_ns, 123);
  ASSERT_EQ(s.numJoints(), 18);
  EXPECT_EQ(s.q(17), 0.1 * 17);
  EXPECT_EQ(s.dq(3), -0.03);
  EXPECT_EQ(s.tau.norm(), 0.0);  // no torques in an estimate
  EXPECT_EQ(s.base_position.z(), 0.5);
  EXPECT_EQ(s.base_orientation.w(), std::sqrt(0.5));
  EXPECT_EQ(s.base_orientation.z(), std::sqrt(0.5));
  EXPECT_EQ(s.base_linear_velocity.x(), 0.2);
  EXPECT_EQ(s.base_angular_velocity.z(), 0.3);
  EXPECT_STREQ(observedModeName(tether_SERVER_MODE_SAFE_STOP), "safe stop");
}

TEST(ObserverCodec, ABadObservationIsRefusedByFieldAndLeavesTheStateAsItWas) {
  RobotStateSample s;
  s.setJoints(2);
  auto refused = [&](tether_RobotObservation o) {
    const auto error = decodeState(o, RobotStateLimits{}, s);
    return error ? describe(*error) : std::string("accepted");
  };
  tether_RobotObservation o = validObservation(6);
  o.dq[5] = std::nan("");
  EXPECT_EQ(refused(o), "not_a_number in dq");
  o = validObservation(6);
  o.ee_reference_world[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refused(o), "infinite in ee_reference_world");
  o = validObservation(6);
  o.num_joints = tether_MAX_JOINTS + 1;
  EXPECT_EQ(refused(o), "out_of_bounds in num_joints");
  o = validObservation(6);
  o.base_pose_world.orientation[0] = 2.0;
  EXPECT_EQ(refused(o), "out_of_bounds in base_pose_world.orientation");
  o = validObservation(6);
  const std::int32_t bad_mode = 17;  // what a hostile peer may write: no ServerMode
  std::memcpy(&o.mode, &bad_mode, sizeof bad_mode);
  EXPECT_EQ(refused(o), "out_of_bounds in mode");
  o = validObservation(6);
  o.q[1] = 1e3;
  EXPECT_EQ(refused(o), "out_of_bounds in q");
  EXPECT_EQ(s.numJoints(), 2);  // untouched by every refusal
}

TEST(ObserverCodec, ARenderedForceIsCheckedByField) {
  tether_OperatorRendered r{};
  r.force_world[0] = 3.0;
  r.passivity_cut_world[2] = -0.5;
  EXPECT_FALSE(check(r).has_value());
  r.measured_force_world[1] = std::nan("");
  ASSERT_TRUE(check(r).has_value());
  EXPECT_EQ(describe(*check(r)), "not_a_number in measured_force_world");
  r.measured_force_world[1] = 0.0;
  r.force_world[0] = 2e4;
  EXPECT_EQ(describe(*check(r)), "out_of_bounds in force_world");
  r.force_world[0] = 3.0;
  r.torque_world[2] = 0.4;
  EXPECT_FALSE(check(r, 1e4, 0.5).has_value());
  r.passivity_torque_cut_world[1] = std::nan("");
  EXPECT_EQ(describe(*check(r)), "not_a_number in passivity_torque_cut_world");
  r.passivity_torque_cut_world[1] = 0.0;
  r.measured_torque_world[0] = 0.6;  // |measured| 0.6 N m over the 0.5 N m bound
  EXPECT_EQ(describe(*check(r, 1e4, 0.5)), "out_of_bounds in measured_torque_world");
}

}  // namespace
}  // namespace tether
