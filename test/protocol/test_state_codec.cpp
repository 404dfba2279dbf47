// The robot streams' codec (protocol/state_codec.hpp): encode -> decode gives the sample back
// exactly, each malformed field is refused under its own name, and the measured state becomes the
// model's coordinates with a continuous yaw.

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "protocol/state_codec.hpp"

namespace tether {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

RobotStateSample sampleState() {
  RobotStateSample s;
  s.seq = 41;
  s.stamp_ns = 123'456'789;
  s.setJoints(5);
  for (int j = 0; j < 5; ++j) {
    s.q(j) = 0.1 * j - 0.2;
    s.dq(j) = -0.3 * j;
    s.tau(j) = 1.5 * j + 0.25;
  }
  s.base_position = Eigen::Vector3d(1.0, -2.0, 0.45);
  s.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  s.base_linear_velocity = Eigen::Vector3d(0.2, 0.0, -0.1);
  s.base_angular_velocity = Eigen::Vector3d(0.01, -0.02, 0.3);
  s.contact = {true, false, true, true};
  s.ft_force = Eigen::Vector3d(3.0, -4.0, 12.0);
  s.ft_torque = Eigen::Vector3d(-0.5, 0.25, 0.125);
  return s;
}

void expectSame(const RobotStateSample& a, const RobotStateSample& b) {
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
  ASSERT_EQ(a.numJoints(), b.numJoints());
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.dq, b.dq);
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_EQ(a.base_position, b.base_position);
  EXPECT_EQ(a.base_orientation.coeffs(), b.base_orientation.coeffs());
  EXPECT_EQ(a.base_linear_velocity, b.base_linear_velocity);
  EXPECT_EQ(a.base_angular_velocity, b.base_angular_velocity);
  EXPECT_EQ(a.contact, b.contact);
  EXPECT_EQ(a.ft_force, b.ft_force);
  EXPECT_EQ(a.ft_torque, b.ft_torque);
}

TEST(StateCodec, RobotStateRoundTripIsExact) {
  const RobotStateSample s = sampleState();
  tether_RobotState wire{};
  encode(s, wire);
  EXPECT_EQ(wire.num_joints, 5u);
  EXPECT_EQ(wire.q[3], 0.1 * 3 - 0.2);
  EXPECT_EQ(wire.tau[4], 1.5 * 4 + 0.25);
  EXPECT_EQ(wire.base_pose_world.orientation[0], s.base_orientation.w());
  EXPECT_EQ(wire.base_pose_world.orientation[3], s.base_orientation.z());
  EXPECT_EQ(wire.base_twist_world[5], 0.3);
  EXPECT_TRUE(wire.contact[2]);
  EXPECT_FALSE(wire.contact[1]);
  EXPECT_EQ(wire.ft_torque_world[2], 0.125);
  RobotStateSample back;
  ASSERT_FALSE(decode(wire, RobotStateLimits{}, back));
  expectSame(s, back);
}

TEST(StateCodec, JointCommandRoundTripIsExact) {
  JointCommandSample c;
  c.seq = 7;
  c.stamp_ns = -5;
  c.setJoints(3);
  c.tau_ff << 1.0, -2.0, 0.5;
  c.q_ref << 0.1, -0.2, 0.3;
  c.dq_ref << 0.0, 0.5, -1.0;
  c.kp << 100.0, 50.0, 0.0;
  c.kd << 2.0, 1.0, 3.0;
  tether_JointCommand wire{};
  encode(c, wire);
  EXPECT_EQ(wire.num_joints, 3u);
  EXPECT_EQ(wire.kp[1], 50.0);
  EXPECT_EQ(wire.dq_ref[2], -1.0);
  JointCommandSample back;
  ASSERT_FALSE(decode(wire, JointCommandLimits{}, back));
  EXPECT_EQ(back.seq, 7u);
  EXPECT_EQ(back.stamp_ns, -5);
  EXPECT_EQ(back.tau_ff, c.tau_ff);
  EXPECT_EQ(back.q_ref, c.q_ref);
  EXPECT_EQ(back.dq_ref, c.dq_ref);
  EXPECT_EQ(back.kp, c.kp);
  EXPECT_EQ(back.kd, c.kd);
}

struct Corruption {
  std::string name;
  std::function<void(tether_RobotState&)> apply;
  RejectReason reason;
  std::string field;
};

TEST(StateCodec, EachMalformedStateFieldIsRefusedByName) {
  tether_RobotState good{};
  encode(sampleState(), good);
  const std::vector<Corruption> cases = {
      {"q NaN", [](tether_RobotState& m) { m.q[2] = kNaN; }, RejectReason::kNotANumber, "q"},
      {"dq Inf", [](tether_RobotState& m) { m.dq[0] = kInf; }, RejectReason::kInfinite, "dq"},
      {"tau NaN", [](tether_RobotState& m) { m.tau[4] = kNaN; }, RejectReason::kNotANumber, "tau"},
      {"q too far", [](tether_RobotState& m) { m.q[1] = 101.0; }, RejectReason::kOutOfBounds, "q"},
      {"dq too fast", [](tether_RobotState& m) { m.dq[3] = -1e3; }, RejectReason::kOutOfBounds,
       "dq"},
      {"tau too large", [](tether_RobotState& m) { m.tau[0] = 2001.0; }, RejectReason::kOutOfBounds,
       "tau"},
      {"twist NaN", [](tether_RobotState& m) { m.base_twist_world[4] = kNaN; },
       RejectReason::kNotANumber, "base_twist_world"},
      {"force Inf", [](tether_RobotState& m) { m.ft_force_world[1] = -kInf; },
       RejectReason::kInfinite, "ft_force_world"},
      {"torque NaN", [](tether_RobotState& m) { m.ft_torque_world[0] = kNaN; },
       RejectReason::kNotANumber, "ft_torque_world"},
      {"position NaN", [](tether_RobotState& m) { m.base_pose_world.position[2] = kNaN; },
       RejectReason::kNotANumber, "base_pose_world.position"},
      {"position too far", [](tether_RobotState& m) { m.base_pose_world.position[0] = 2e6; },
       RejectReason::kOutOfBounds, "base_pose_world.position"},
      {"orientation not unit",
       [](tether_RobotState& m) { m.base_pose_world.orientation[0] *= 1.1; },
       RejectReason::kOutOfBounds, "base_pose_world.orientation"},
      {"too many joints", [](tether_RobotState& m) { m.num_joints = tether_MAX_JOINTS + 1; },
       RejectReason::kOutOfBounds, "num_joints"},
      // NaN beats bounds, whatever the order of the fields.
      {"NaN after bounds",
       [](tether_RobotState& m) {
         m.q[0] = 500.0;
         m.ft_torque_world[2] = kNaN;
       },
       RejectReason::kNotANumber, "ft_torque_world"},
  };
  for (const Corruption& c : cases) {
    tether_RobotState bad = good;
    c.apply(bad);
    RobotStateSample out;
    out.seq = 999;
    const auto error = decode(bad, RobotStateLimits{}, out);
    ASSERT_TRUE(error) << c.name;
    EXPECT_EQ(error->reason, c.reason) << c.name;
    EXPECT_STREQ(error->field, c.field.c_str()) << c.name;
    EXPECT_EQ(out.seq, 999u) << c.name << ": a refused sample leaves out as it was";
  }
  EXPECT_EQ(describe(*check(
                [&] {
                  tether_RobotState m = good;
                  m.dq[1] = kNaN;
                  return m;
                }(),
                RobotStateLimits{})),
            "not_a_number in dq");
}

TEST(StateCodec, EachMalformedCommandFieldIsRefusedByName) {
  JointCommandSample c;
  c.setJoints(4);
  c.kp.setConstant(10.0);
  c.kd.setConstant(1.0);
  tether_JointCommand good{};
  encode(c, good);
  ASSERT_FALSE(check(good, JointCommandLimits{}));
  struct Case {
    std::function<void(tether_JointCommand&)> apply;
    RejectReason reason;
    const char* field;
  };
  const std::vector<Case> cases = {
      {[](tether_JointCommand& m) { m.tau_ff[3] = kNaN; }, RejectReason::kNotANumber, "tau_ff"},
      {[](tether_JointCommand& m) { m.q_ref[0] = kInf; }, RejectReason::kInfinite, "q_ref"},
      {[](tether_JointCommand& m) { m.dq_ref[1] = kNaN; }, RejectReason::kNotANumber, "dq_ref"},
      {[](tether_JointCommand& m) { m.kp[2] = kNaN; }, RejectReason::kNotANumber, "kp"},
      {[](tether_JointCommand& m) { m.kd[0] = kInf; }, RejectReason::kInfinite, "kd"},
      {[](tether_JointCommand& m) { m.tau_ff[1] = 3000.0; }, RejectReason::kOutOfBounds, "tau_ff"},
      {[](tether_JointCommand& m) { m.q_ref[2] = -101.0; }, RejectReason::kOutOfBounds, "q_ref"},
      {[](tether_JointCommand& m) { m.dq_ref[3] = 101.0; }, RejectReason::kOutOfBounds, "dq_ref"},
      {[](tether_JointCommand& m) { m.kp[1] = -1.0; }, RejectReason::kOutOfBounds, "kp"},
      {[](tether_JointCommand& m) { m.kd[2] = 2e5; }, RejectReason::kOutOfBounds, "kd"},
      {[](tether_JointCommand& m) { m.num_joints = 100; }, RejectReason::kOutOfBounds,
       "num_joints"},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    tether_JointCommand bad = good;
    cases[k].apply(bad);
    JointCommandSample out;
    const auto error = decode(bad, JointCommandLimits{}, out);
    ASSERT_TRUE(error) << "case " << k;
    EXPECT_EQ(error->reason, cases[k].reason) << "case " << k;
    EXPECT_STREQ(error->field, cases[k].field) << "case " << k;
    EXPECT_EQ(out.numJoints(), 0) << "case " << k;
  }
  // The same checks on a command that was never on the wire.
  c.kd(1) = kNaN;
  const auto error = check(c, JointCommandLimits{});
  ASSERT_TRUE(error);
  EXPECT_EQ(error->reason, RejectReason::kNotANumber);
  EXPECT_STREQ(error->field, "kd");
}

Eigen::Quaterniond zyx(double yaw, double pitch, double roll) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

TEST(StateCodec, ModelConfigurationIsBasePositionEulerAnglesThenJoints) {
  RobotStateSample s = sampleState();
  s.base_orientation = zyx(0.4, -0.2, 0.1);
  s.base_orientation.coeffs() *= 1.0005;  // as measured: not quite unit, normalized first
  Eigen::VectorXd q(11);
  modelConfiguration(s, 6, q);
  EXPECT_EQ(q.head<3>(), s.base_position);
  EXPECT_NEAR(q(3), 0.4, 1e-12);
  EXPECT_NEAR(q(4), -0.2, 1e-12);
  EXPECT_NEAR(q(5), 0.1, 1e-12);
  EXPECT_EQ(q.tail<5>(), s.q.head<5>());
  // A fixed base: the joints alone.
  Eigen::VectorXd q_arm(5);
  modelConfiguration(s, 0, q_arm);
  EXPECT_EQ(q_arm, s.q.head<5>());
}

TEST(StateCodec, AWrappedYawDecodesToTheContinuousValue) {
  // The base turns from yaw 3.0 to 3.4 rad: the measured quaternion's yaw wraps to 3.4 - 2 pi.
  RobotStateSample s = sampleState();
  s.base_orientation = zyx(3.4, 0.05, -0.03);
  Eigen::VectorXd q(11);
  modelConfiguration(s, 6, q);
  EXPECT_NEAR(q(3), 3.4 - 2.0 * M_PI, 1e-12);
  EXPECT_NEAR(unwrapYaw(q(3), 3.0), 3.4, 1e-12);
  // Two turns on, and back across -pi.
  EXPECT_NEAR(unwrapYaw(q(3), 3.0 + 4.0 * M_PI), 3.4 + 4.0 * M_PI, 1e-9);
  EXPECT_NEAR(unwrapYaw(3.1, -3.0), 3.1 - 2.0 * M_PI, 1e-12);
  // Within (-pi, pi] of the previous yaw it is the yaw itself.
  EXPECT_EQ(unwrapYaw(0.25, 0.2), 0.2 + (0.25 - 0.2));
}

TEST(StateCodec, ModelVelocityIsEulerRatesAtTheConfiguration) {
  RobotStateSample s = sampleState();
  s.base_orientation = zyx(3.4, 0.0, 0.0);
  s.base_angular_velocity = Eigen::Vector3d(0.0, 0.0, 0.7);  // about z at zero pitch and roll
  Eigen::VectorXd q(11), v(11);
  modelConfiguration(s, 6, q);
  q(3) = unwrapYaw(q(3), 3.0);
  modelVelocity(s, 6, q, v);
  EXPECT_EQ(v.head<3>(), s.base_linear_velocity);
  EXPECT_NEAR(v(3), 0.7, 1e-12);  // yaw rate
  EXPECT_NEAR(v(4), 0.0, 1e-12);
  EXPECT_NEAR(v(5), 0.0, 1e-12);
  EXPECT_EQ(v.tail<5>(), s.dq.head<5>());
}

TEST(StateCodec, BaseCoordinatesFromARotationMatchThoseFromItsQuaternion) {
  const Eigen::Quaterniond orientation = zyx(-2.5, 0.3, 1.2);
  const Eigen::Vector3d p(0.1, 0.2, 0.3);
  const BaseCoordinates a = floatingBaseCoordinates(p, orientation.toRotationMatrix());
  const BaseCoordinates b = floatingBaseCoordinates(p, orientation);
  EXPECT_NEAR(a(3), -2.5, 1e-12);
  EXPECT_NEAR(a(4), 0.3, 1e-12);
  EXPECT_NEAR(a(5), 1.2, 1e-12);
  EXPECT_TRUE(a.isApprox(b, 1e-14));
}

}  // namespace
}  // namespace tether
