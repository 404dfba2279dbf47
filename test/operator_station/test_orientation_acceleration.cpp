// The 6-DoF target and the target acceleration at the operator station: the motions' derivatives
// (finite differences), the orientation coupling's mapping, clutch and scaling, the acceleration
// filter's stated delay, replay CSVs with quaternions, and the wire sample that carries them.

#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/clock.hpp"
#include "common/rotations.hpp"
#include "operator_station/device/replay_device.hpp"
#include "operator_station/device/sim_device.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "operator_station/link/loopback_spring_wall.hpp"
#include "operator_station/link/wire_samples.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "operator_station/teleop/acceleration_estimate.hpp"
#include "operator_station/teleop/position_coupling.hpp"
#include "protocol/target_codec.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a * b.transpose()).angle();
}

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

std::string csvError(const std::string& text) {
  const std::string path = writeFile("traj_q.csv", text);
  try {
    loadTrajectoryCsv(path);
  } catch (const std::runtime_error& e) {
    return std::string(e.what()).substr(path.size());
  }
  return "no error";
}

TEST(IntendedTrajectories, AccelerationsAreTheDerivativesOfTheVelocities) {
  std::vector<std::unique_ptr<IntendedTrajectory>> motions;
  motions.push_back(makeSmoothRandom(7, 0.04, 0.5));
  motions.push_back(makeCircle(0.03, 4.0));
  motions.push_back(makeFigureEight(0.04, 6.0));
  motions.push_back(makeReachSequence(3, 0.05, 1.0, 0.3));
  motions.push_back(makeZigZag(0.05, 2.0, 0.01));
  motions.push_back(std::make_unique<PoseReachSequence>(5, 0.03, 0.6, 0.8, 0.4));
  motions.push_back(std::make_unique<ReversingStrokes>(0.03, 0.15, 0.1));
  const double h = 1e-6;
  for (const auto& motion : motions) {
    for (double t = 0.013; t < 9.0; t += 0.0537) {
      const IntendedSample s = motion->sample(t);
      const Eigen::Vector3d dv =
          (motion->sample(t + h).velocity - motion->sample(t - h).velocity) / (2 * h);
      const Eigen::Vector3d dx =
          (motion->sample(t + h).position - motion->sample(t - h).position) / (2 * h);
      ASSERT_LT((s.acceleration - dv).norm(), 1e-4) << motion->describe() << " at t = " << t;
      ASSERT_LT((s.velocity - dx).norm(), 1e-6) << motion->describe() << " at t = " << t;
    }
  }
}

TEST(IntendedTrajectories, ThePoseReachTurnsTheWristAtItsAngularVelocity) {
  const PoseReachSequence motion(5, 0.03, 0.6, 0.8, 0.4);
  const double h = 1e-6;
  double largest_turn = 0.0;
  for (double t = 0.0; t < 12.0; t += 0.0173) {
    const IntendedSample s = motion.sample(t);
    ASSERT_TRUE(s.has_orientation);
    // omega = Log(R(t + h) R(t - h)^T) / 2h in F_h (world-fixed axes).
    const Eigen::Vector3d fd =
        so3Log(motion.sample(t + h).orientation.toRotationMatrix() *
               motion.sample(t - h).orientation.toRotationMatrix().transpose()) /
        (2 * h);
    ASSERT_LT((s.angular_velocity - fd).norm(), 1e-6) << "t = " << t;
    if (!motion.moving(t)) {
      EXPECT_EQ(s.angular_velocity.norm(), 0.0);
    }
    largest_turn = std::max(largest_turn, Eigen::AngleAxisd(s.orientation).angle());
  }
  EXPECT_GT(largest_turn, 0.3);
  EXPECT_LE(largest_turn, 0.6 + 1e-9);
  EXPECT_TRUE(motion.moving(0.1));
  EXPECT_FALSE(motion.moving(1.0));
}

TEST(IntendedTrajectories, ReversingStrokesTurnAtTheirAmplitudeAtFullSpeedBetween) {
  const double A = 0.03, V = 0.15, T = 0.1;
  const ReversingStrokes motion(A, V, T);
  const std::vector<double> turns = motion.reversalTimes(5.0);
  ASSERT_GT(turns.size(), 5u);
  for (std::size_t k = 0; k < turns.size(); ++k) {
    const IntendedSample s = motion.sample(turns[k]);
    EXPECT_NEAR(s.velocity.y(), 0.0, 1e-12) << k;
    EXPECT_NEAR(s.position.y(), motion.turnPosition(static_cast<int>(k)), 1e-12) << k;
    // The peak deceleration of a minimum-jerk velocity blend: 1.875 x 2 V / T.
    EXPECT_NEAR(std::abs(s.acceleration.y()), 1.875 * 2 * V / T, 1e-9) << k;
    // Half-way between two turns the stroke cruises at full speed.
    if (k + 1 < turns.size()) {
      const IntendedSample mid = motion.sample(0.5 * (turns[k] + turns[k + 1]));
      EXPECT_NEAR(std::abs(mid.velocity.y()), V, 1e-12);
      EXPECT_EQ(mid.acceleration.y(), 0.0);
    }
  }
  EXPECT_THROW(ReversingStrokes(0.01, 0.15, 0.1), std::invalid_argument);
}

TEST(TrajectoryCsv, QuaternionColumnsTurnTheHandleAlongTheGeodesic) {
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 0, 1)));
  const std::string path = writeFile(
      "q.csv", fmt::format("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n2,0.02,0,0,{},{},{},{}\n", q1.w(),
                           q1.x(), q1.y(), q1.z()));
  const SampledTrajectory trajectory = loadTrajectoryCsv(path);
  ASSERT_TRUE(trajectory.hasOrientation());
  const IntendedSample s = trajectory.sample(0.5);
  EXPECT_TRUE(s.has_orientation);
  EXPECT_TRUE(s.clutch);
  EXPECT_NEAR(Eigen::AngleAxisd(s.orientation).angle(), 0.1, 1e-12);
  EXPECT_LT((s.angular_velocity - Eigen::Vector3d(0, 0, 0.2)).norm(), 1e-12);
  // The replay device reports it.
  SimClock clock;
  ReplayDevice device(clock, trajectory);
  device.open();
  clock.advance(1000 * kMs);
  const DeviceReading r = device.read();
  EXPECT_TRUE(r.has_orientation);
  EXPECT_NEAR(Eigen::AngleAxisd(r.orientation).angle(), 0.2, 1e-12);
  // With the clutch column too; a position-only file has no orientation.
  EXPECT_TRUE(
      loadTrajectoryCsv(writeFile("qc.csv", "t,x,y,z,clutch,qw,qx,qy,qz\n0,0,0,0,1,0,1,0,0\n"))
          .hasOrientation());
  EXPECT_FALSE(loadTrajectoryCsv(writeFile("p.csv", "t,x,y,z\n0,0,0,0\n")).hasOrientation());
}

TEST(TrajectoryCsv, BadQuaternionColumnsAreNamed) {
  EXPECT_EQ(csvError("t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n"),
            ":1:8: header column 8 must be 'qz' (header must be t,x,y,z[,clutch][,qw,qx,qy,qz])");
  EXPECT_EQ(csvError("t,x,y,z,clutch,qw,qx,qz,qy\n"),
            ":1:8: header column 8 must be 'qy' (header must be t,x,y,z[,clutch][,qw,qx,qy,qz])");
  EXPECT_EQ(csvError("t,x,y,z,w\n"),
            ":1:5: header column 5 must be 'clutch' or 'qw' (header "
            "must be t,x,y,z[,clutch][,qw,qx,qy,qz])");
  EXPECT_EQ(csvError("t,x,y,z,qw,qx,qy,qz,extra\n"),
            ":1:9: too many header columns (expected t,x,y,z[,clutch][,qw,qx,qy,qz])");
  EXPECT_EQ(csvError("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\n1,0,0,0,0.9,0,0,0\n"),
            ":3:5: the quaternion (qw, qx, qy, qz) = (0.9, 0, 0, 0) is not a unit quaternion "
            "(norm 0.900000, must be within 0.001 of 1)");
  EXPECT_EQ(csvError("t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,nan,0\n"),
            ":2:7: 'nan' is not a finite number (column qy)");
}

TEST(OrientationCoupling, TheTurnIsMappedIntoTheRobotFrameAndReanchoredOnClutchIn) {
  CouplingParameters p;
  p.device_to_robot = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  OrientationCoupling coupling(p);
  const Eigen::Matrix3d R_ee = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  coupling.reset(R_ee);
  // Not anchored yet: R_d holds the end effector's orientation whatever the handle does.
  const Eigen::Quaterniond start(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(angleBetween(coupling.update(start, Eigen::Vector3d::Zero(), true).R_d, R_ee), 1e-15);
  coupling.engage(start, R_ee);
  EXPECT_LT(angleBetween(coupling.update(start, Eigen::Vector3d::Zero(), true).R_d, R_ee), 1e-12);
  // Turning the handle 0.2 rad about F_h's x turns R_d 0.2 rad about R_rh x = F_r's y.
  const Eigen::Quaterniond turned =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())) * start;
  const Eigen::Vector3d omega_h(0.5, 0, 0);
  const OrientationTargetRobotFrame& t = coupling.update(turned, omega_h, true);
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_ee;
  EXPECT_LT(angleBetween(t.R_d, expected), 1e-12);
  EXPECT_LT((t.omega_d - Eigen::Vector3d(0, 0.5, 0)).norm(), 1e-12);
  // Clutch out: held, and the handle turning back is not followed; clutch in: no jump.
  EXPECT_EQ(coupling.update(start, omega_h, false).omega_d.norm(), 0.0);
  EXPECT_LT(angleBetween(coupling.target().R_d, expected), 1e-12);
  coupling.engage(start, R_ee);
  EXPECT_LT(angleBetween(coupling.update(start, Eigen::Vector3d::Zero(), true).R_d, expected),
            1e-12);
}

TEST(OrientationCoupling, ScaledTurnsKeepOmegaTheDerivativeOfRd) {
  CouplingParameters p;
  p.rotation_scale = 0.5;
  OrientationCoupling coupling(p);
  coupling.reset(Eigen::Matrix3d::Identity());
  coupling.engage(Eigen::Quaterniond::Identity(), Eigen::Matrix3d::Identity());
  // The handle along R_h(t) = Exp(t w1) Exp(t^2 w2): a turn whose axis changes.
  const Eigen::Vector3d w1(0.4, -0.2, 0.9), w2(0.3, 0.5, 0.0);
  auto handle = [&](double t) {
    return Eigen::Matrix3d(so3Exp(t * w1) * so3Exp(t * t * w2));
  };
  const double h = 1e-6;
  for (double t = 0.1; t < 1.0; t += 0.2) {
    const Eigen::Vector3d omega_h = so3Log(handle(t + h) * handle(t - h).transpose()) / (2 * h);
    const Eigen::Vector3d omega_d =
        coupling.update(Eigen::Quaterniond(handle(t)), omega_h, true).omega_d;
    const Eigen::Matrix3d R_d = coupling.target().R_d;
    EXPECT_NEAR(Eigen::AngleAxisd(R_d).angle(), 0.5 * Eigen::AngleAxisd(handle(t)).angle(), 1e-9);
    const Eigen::Matrix3d R_plus =
        coupling.update(Eigen::Quaterniond(handle(t + h)), omega_h, true).R_d;
    const Eigen::Matrix3d R_minus =
        coupling.update(Eigen::Quaterniond(handle(t - h)), omega_h, true).R_d;
    EXPECT_LT((omega_d - so3Log(R_plus * R_minus.transpose()) / (2 * h)).norm(), 1e-6) << t;
  }
}

TEST(AccelerationEstimate, LagsAConstantJerkByItsStatedDelay) {
  const double dt = 1e-3, jerk = 3.0;
  AccelerationEstimate estimate(dt, 10.0);
  EXPECT_NEAR(estimate.delaySeconds(), 1.0 / (2 * M_PI * 10.0), 1e-4);
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * dt;
    estimate.update(Eigen::Vector3d(0.5 * jerk * t * t, 0.0, -0.5 * jerk * t * t));
  }
  // a(t) = jerk t: the estimate is jerk (t - delay), to rounding once the start has died out.
  const double t = 2.0;
  EXPECT_NEAR(estimate.value().x(), jerk * (t - estimate.delaySeconds()), 1e-9);
  EXPECT_NEAR(estimate.value().z(), -jerk * (t - estimate.delaySeconds()), 1e-9);
}

TEST(HapticLoop, AWristAndAnAccelerationReachTheWireSample) {
  // The replay device turns 0.4 rad about z over 2 s; the loopback robot has yaw 0 and an end
  // effector at the identity, so R_d turns the same from it. Clutch out 1.0-1.5 s: R_d holds,
  // and engages again without a jump.
  const Eigen::Quaterniond q1(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  std::string csv = "t,x,y,z,clutch,qw,qx,qy,qz\n";
  for (int k = 0; k <= 20; ++k) {
    const double t = 0.1 * k;
    const Eigen::Quaterniond q = Eigen::Quaterniond::Identity().slerp(t / 2.0, q1);
    csv += fmt::format("{},{},0,0,{},{},{},{},{}\n", t, 0.01 * t, (t >= 1.0 && t < 1.5) ? 0 : 1,
                       q.w(), q.x(), q.y(), q.z());
  }
  SimClock clock;
  ReplayDevice device(clock, loadTrajectoryCsv(writeFile("wrist.csv", csv)));
  LoopbackSpringWall link(clock, SpringWallParameters{});
  HapticLoopParameters p;
  p.coupling.scale = 3.0;
  HapticLoop loop(clock, device, link, p);
  device.open();
  double max_step = 0.0;
  Eigen::Matrix3d previous = Eigen::Matrix3d::Identity();
  for (int k = 0; k <= 2000; ++k) {
    loop.tick();
    const TargetCommand& target = loop.state().target;
    if (k > 5) {
      ASSERT_TRUE(target.has_orientation) << k;
      max_step =
          std::max(max_step, angleBetween(target.orientation_d_world.toRotationMatrix(), previous));
    }
    previous = target.orientation_d_world.toRotationMatrix();
    clock.advance(kMs);
  }
  EXPECT_LT(max_step, 0.2 * 1e-3 + 1e-9);  // never more than the handle's 0.2 rad/s x dt
  // Net: the engaged turns, 0.4 rad less the 0.1 rad clutched out.
  EXPECT_NEAR(Eigen::AngleAxisd(previous).angle(), 0.3, 2e-3);
  // The wire sample and back through the robot's codec.
  TargetCommand command = loop.state().target;
  command.has_acceleration = true;
  command.a_d_world = Eigen::Vector3d(0.1, -0.2, 0.3);
  command.omega_d_world = Eigen::Vector3d(0.0, 0.0, 0.2);
  tether_TeleopTarget wire;
  toWire(command, wire);
  TargetSample decoded;
  ASSERT_FALSE(decode(wire, TargetLimits{}, decoded).has_value());
  EXPECT_TRUE(decoded.has_orientation);
  EXPECT_LT(decoded.orientation_d.angularDistance(command.orientation_d_world), 1e-12);
  EXPECT_EQ(decoded.omega_d, command.omega_d_world);
  EXPECT_TRUE(decoded.has_acceleration);
  EXPECT_EQ(decoded.a_d, command.a_d_world);
}

TEST(HapticLoop, TheSimDeviceSendsItsHandlesAccelerationScaledIntoTheTarget) {
  SimClock clock;
  auto human = std::make_shared<HumanOperatorModel>(HandParameters{}, makeCircle(0.02, 1.0));
  SimDevice device(clock, SimDeviceParameters{}, human);
  LoopbackSpringWall link(clock, SpringWallParameters{});
  HapticLoopParameters p;
  p.coupling.scale = 3.0;
  HapticLoop loop(clock, device, link, p);
  device.open();
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3d> a;
  for (int k = 0; k <= 1500; ++k) {
    loop.tick();
    v.push_back(loop.state().target.v_d_world);
    a.push_back(loop.state().target.a_d_world);
    EXPECT_FALSE(loop.state().target.has_orientation);  // a circle has no wrist motion
    clock.advance(kMs);
  }
  ASSERT_TRUE(loop.state().target.has_acceleration);
  // a_d is the derivative of v_d = S v_h: the device's exact step, against a central difference.
  double worst = 0.0, largest = 0.0;
  for (std::size_t k = 1000; k + 1 < v.size(); ++k) {
    const Eigen::Vector3d fd = (v[k + 1] - v[k - 1]) / 2e-3;
    worst = std::max(worst, (a[k] - fd).norm());
    largest = std::max(largest, a[k].norm());
  }
  EXPECT_GT(largest, 1.0);
  EXPECT_LT(worst, 0.02 * largest);
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

TEST(HapticLoop, AnAccelerationBeyondTheWiresBoundIsSaturatedNotRefused) {
  // A step in the replayed velocity (0 to 1 m/s within a millisecond, x 3 coupling): the
  // estimate's first ticks are far beyond the 50 m/s^2 a target may carry.
  const std::string csv = "t,x,y,z\n0,0,0,0\n0.5,0,0,0\n0.501,0.001,0,0\n0.6,0.1,0,0\n";
  SimClock clock;
  ReplayDevice device(clock, loadTrajectoryCsv(writeFile("step.csv", csv)));
  LoopbackSpringWall link(clock, SpringWallParameters{});
  HapticLoopParameters p;
  p.coupling.scale = 3.0;
  HapticLoop loop(clock, device, link, p);
  device.open();
  double largest = 0.0;
  for (int k = 0; k <= 600; ++k) {
    loop.tick();
    const TargetCommand& target = loop.state().target;
    largest = std::max(largest, target.a_d_world.norm());
    tether_TeleopTarget wire;
    toWire(target, wire);
    TargetSample decoded;
    ASSERT_FALSE(decode(wire, TargetLimits{}, decoded).has_value()) << k;
    clock.advance(kMs);
  }
  EXPECT_NEAR(largest, 0.99 * TargetLimits{}.max_acceleration_mps2, 1e-9);
}

}  // namespace
}  // namespace tether
