// The target stream's codec (protocol/target_codec.hpp): encode -> decode gives the sample back
// exactly, and each malformed field is refused under its own name.

#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "protocol/target_codec.hpp"

namespace tether {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TargetSample sampleTarget() {
  TargetSample s;
  s.seq = 12;
  s.stamp_ns = 987'654'321;
  s.frame = TargetFrame::kRobotYaw;
  s.clutch_engaged = true;
  s.x_d = Eigen::Vector3d(0.5, -0.25, 0.75);
  s.v_d = Eigen::Vector3d(0.1, 0.0, -0.2);
  s.has_orientation = true;
  s.orientation_d =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  s.omega_d = Eigen::Vector3d(0.0, 0.4, -0.1);
  s.has_acceleration = true;
  s.a_d = Eigen::Vector3d(1.0, 2.0, -3.0);
  s.echo_wrench_seq = 55;
  s.echo_wrench_stamp_ns = 111;
  s.echo_wrench_received_ns = 222;
  s.energy.session = 9;
  s.energy.paired_session = 4;
  s.energy.energy_in = {0.5, 1.5, 2.5};
  s.energy.energy_out = {0.25, 0.0, 1.0};
  s.energy.energy_rot_in = {0.125, 0.0625, 3.5};
  s.energy.energy_rot_out = {0.0, 0.75, 0.375};
  s.walk_enabled = true;
  s.base_velocity_robot = Eigen::Vector2d(0.25, -0.125);
  s.base_yaw_rate = -0.375;
  return s;
}

TEST(TargetCodec, RoundTripIsExact) {
  const TargetSample s = sampleTarget();
  tether_TeleopTarget wire{};
  encode(s, wire);
  EXPECT_EQ(wire.frame, tether_FRAME_ROBOT_YAW);
  EXPECT_EQ(wire.x_d[2], 0.75);
  EXPECT_EQ(wire.orientation_d[0], s.orientation_d.w());
  EXPECT_EQ(wire.a_d[2], -3.0);
  EXPECT_EQ(wire.energy_session, 9u);
  EXPECT_EQ(wire.energy_in[2], 2.5);
  EXPECT_EQ(wire.energy_rot_in[2], 3.5);
  EXPECT_EQ(wire.energy_rot_out[1], 0.75);
  TargetSample back;
  ASSERT_FALSE(decode(wire, TargetLimits{}, back));
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_EQ(back.stamp_ns, s.stamp_ns);
  EXPECT_EQ(back.frame, TargetFrame::kRobotYaw);
  EXPECT_TRUE(back.clutch_engaged);
  EXPECT_EQ(back.x_d, s.x_d);
  EXPECT_EQ(back.v_d, s.v_d);
  EXPECT_TRUE(back.has_orientation);
  EXPECT_EQ(back.orientation_d.coeffs(), s.orientation_d.coeffs());
  EXPECT_EQ(back.omega_d, s.omega_d);
  EXPECT_TRUE(back.has_acceleration);
  EXPECT_EQ(back.a_d, s.a_d);
  EXPECT_EQ(back.echo_wrench_seq, 55u);
  EXPECT_EQ(back.echo_wrench_stamp_ns, 111);
  EXPECT_EQ(back.echo_wrench_received_ns, 222);
  EXPECT_EQ(back.energy.session, 9u);
  EXPECT_EQ(back.energy.paired_session, 4u);
  EXPECT_EQ(back.energy.energy_in, s.energy.energy_in);
  EXPECT_EQ(back.energy.energy_out, s.energy.energy_out);
  EXPECT_EQ(back.energy.energy_rot_in, s.energy.energy_rot_in);
  EXPECT_EQ(back.energy.energy_rot_out, s.energy.energy_rot_out);
  EXPECT_EQ(wire.base_velocity_robot[1], -0.125);
  EXPECT_TRUE(back.walk_enabled);
  EXPECT_EQ(back.base_velocity_robot, s.base_velocity_robot);
  EXPECT_EQ(back.base_yaw_rate, -0.375);
  // F_w round trips too.
  TargetSample world = s;
  world.frame = TargetFrame::kWorld;
  encode(world, wire);
  EXPECT_EQ(wire.frame, tether_FRAME_WORLD);
  ASSERT_FALSE(decode(wire, TargetLimits{}, back));
  EXPECT_EQ(back.frame, TargetFrame::kWorld);
}

TEST(TargetCodec, EachMalformedFieldIsRefusedByName) {
  tether_TeleopTarget good{};
  encode(sampleTarget(), good);
  struct Case {
    std::function<void(tether_TeleopTarget&)> apply;
    RejectReason reason;
    const char* field;
  };
  const std::vector<Case> cases = {
      {[](tether_TeleopTarget& m) { m.x_d[0] = kNaN; }, RejectReason::kNotANumber, "x_d"},
      {[](tether_TeleopTarget& m) { m.v_d[2] = kInf; }, RejectReason::kInfinite, "v_d"},
      {[](tether_TeleopTarget& m) { m.orientation_d[1] = kNaN; }, RejectReason::kNotANumber,
       "orientation_d"},
      {[](tether_TeleopTarget& m) { m.omega_d[0] = kInf; }, RejectReason::kInfinite, "omega_d"},
      {[](tether_TeleopTarget& m) { m.a_d[1] = kNaN; }, RejectReason::kNotANumber, "a_d"},
      {[](tether_TeleopTarget& m) { m.energy_in[0] = kNaN; }, RejectReason::kNotANumber,
       "energy_in"},
      {[](tether_TeleopTarget& m) { m.energy_out[2] = kInf; }, RejectReason::kInfinite,
       "energy_out"},
      {[](tether_TeleopTarget& m) { m.energy_in[1] = -1.0; }, RejectReason::kOutOfBounds,
       "energy_in"},
      {[](tether_TeleopTarget& m) { m.energy_out[0] = 2e9; }, RejectReason::kOutOfBounds,
       "energy_out"},
      {[](tether_TeleopTarget& m) { m.energy_rot_in[2] = kNaN; }, RejectReason::kNotANumber,
       "energy_rot_in"},
      {[](tether_TeleopTarget& m) { m.energy_rot_out[1] = -0.5; }, RejectReason::kOutOfBounds,
       "energy_rot_out"},
      // A peer's 7 where the enum has 0 and 1: written as the integer the wire carries (a value
      // outside the enum cannot be made in C++ without undefined behaviour).
      {[](tether_TeleopTarget& m) {
         const std::int32_t seven = 7;
         std::memcpy(&m.frame, &seven, sizeof seven);
       },
       RejectReason::kOutOfBounds, "frame"},
      {[](tether_TeleopTarget& m) { m.x_d[1] = 21.0; }, RejectReason::kOutOfBounds, "x_d"},
      {[](tether_TeleopTarget& m) { m.v_d[0] = 6.0; }, RejectReason::kOutOfBounds, "v_d"},
      {[](tether_TeleopTarget& m) { m.orientation_d[0] *= 1.01; }, RejectReason::kOutOfBounds,
       "orientation_d"},
      {[](tether_TeleopTarget& m) { m.omega_d[2] = 11.0; }, RejectReason::kOutOfBounds, "omega_d"},
      {[](tether_TeleopTarget& m) { m.a_d[0] = 51.0; }, RejectReason::kOutOfBounds, "a_d"},
      {[](tether_TeleopTarget& m) { m.base_velocity_robot[1] = kNaN; }, RejectReason::kNotANumber,
       "base_velocity_robot"},
      {[](tether_TeleopTarget& m) { m.base_yaw_rate = -kInf; }, RejectReason::kInfinite,
       "base_yaw_rate"},
      // |(1.5, 1.5)| = 2.12 m/s beyond the wire's 2 m/s, though each axis is within it.
      {[](tether_TeleopTarget& m) {
         m.base_velocity_robot[0] = 1.5;
         m.base_velocity_robot[1] = 1.5;
       },
       RejectReason::kOutOfBounds, "base_velocity_robot"},
      {[](tether_TeleopTarget& m) { m.base_yaw_rate = 3.01; }, RejectReason::kOutOfBounds,
       "base_yaw_rate"},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    tether_TeleopTarget bad = good;
    cases[k].apply(bad);
    TargetSample out;
    const auto error = decode(bad, TargetLimits{}, out);
    ASSERT_TRUE(error) << "case " << k;
    EXPECT_EQ(error->reason, cases[k].reason) << "case " << k;
    EXPECT_STREQ(error->field, cases[k].field) << "case " << k;
    EXPECT_EQ(out.seq, 0u) << "case " << k << ": a refused sample leaves out as it was";
  }
}

TEST(TargetCodec, ExtensionsAreCheckedOnlyWhenFlagged) {
  tether_TeleopTarget m{};
  encode(sampleTarget(), m);
  m.has_orientation = false;
  m.has_acceleration = false;
  m.orientation_d[0] = kNaN;
  m.omega_d[1] = 1e9;
  m.a_d[2] = kInf;
  TargetSample out;
  EXPECT_FALSE(decode(m, TargetLimits{}, out));
  EXPECT_FALSE(out.has_orientation);
  EXPECT_FALSE(out.has_acceleration);
  m.has_acceleration = true;
  const auto error = decode(m, TargetLimits{}, out);
  ASSERT_TRUE(error);
  EXPECT_EQ(describe(*error), "infinite in a_d");
}

}  // namespace
}  // namespace tether
