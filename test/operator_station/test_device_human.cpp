#include <cmath>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "operator_station/device/sim_device.hpp"
#include "operator_station/human/human_operator.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

TEST(SimDevice, ConstantForceFromRestMatchesTheMassDamperSolution) {
  SimClock clock;
  SimDeviceParameters p;
  p.specs.workspace_radius_m = 10.0;  // no end stops in this test
  SimDevice device(clock, p, nullptr);
  device.open();
  const Eigen::Vector3d force(1.5, -0.8, 0.3);
  for (int k = 0; k < 1000; ++k) {
    device.commandForce(force);
    clock.advance(kMs);
    device.read();
  }
  const DeviceReading r = device.read();
  // m x'' + b x' = F from rest: x(t) = F/b t - F m / b^2 (1 - exp(-b t / m)).
  const double m = p.mass_kg, b = p.damping_ns_per_m, t = 1.0;
  const Eigen::Vector3d x = force / b * t - force * m / (b * b) * (1 - std::exp(-b * t / m));
  const Eigen::Vector3d v = force / b * (1 - std::exp(-b * t / m));
  EXPECT_LT((r.position_m - x).norm(), 1e-10);
  EXPECT_LT((r.velocity_m_s - v).norm(), 1e-10);
  EXPECT_TRUE(device.status().forces_enabled);
}

TEST(SimDevice, ForcesOffNameTheirCause) {
  SimClock clock;
  SimDeviceParameters p;
  SimDevice device(clock, p, nullptr);
  EXPECT_EQ(device.status().cause, ForceOffCause::kDisconnected);
  device.open();
  device.read();
  EXPECT_EQ(device.status().cause, ForceOffCause::kWatchdog);  // never commanded
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  clock.advance(kMs);
  device.read();
  EXPECT_EQ(device.status().cause, ForceOffCause::kNone);
  clock.advance(60 * kMs);  // > watchdog_s without a command
  device.read();
  EXPECT_EQ(device.status().cause, ForceOffCause::kWatchdog);
  EXPECT_EQ(device.renderedForce(), Eigen::Vector3d::Zero());
  device.commandForce(Eigen::Vector3d(1, 0, 0));
  device.enableForces(false);
  clock.advance(kMs);
  device.read();
  EXPECT_EQ(device.status().cause, ForceOffCause::kSoftware);
  // Non-finite and excessive commands never reach the handle.
  device.enableForces(true);
  device.commandForce(Eigen::Vector3d(NAN, 0, 0));
  clock.advance(kMs);
  device.read();
  EXPECT_EQ(device.renderedForce(), Eigen::Vector3d::Zero());
  device.commandForce(Eigen::Vector3d(100, 0, 0));
  clock.advance(kMs);
  device.read();
  EXPECT_NEAR(device.renderedForce().norm(), p.specs.max_force_n, 1e-12);
}

TEST(SimDevice, OverSpeedTurnsForcesOff) {
  SimClock clock;
  SimDeviceParameters p;
  p.specs.workspace_radius_m = 10.0;
  p.max_speed_m_s = 0.5;
  SimDevice device(clock, p, nullptr);
  device.open();
  bool tripped = false;
  for (int k = 0; k < 2000 && !tripped; ++k) {
    device.commandForce(Eigen::Vector3d(12, 0, 0));
    clock.advance(kMs);
    const DeviceReading r = device.read();
    tripped = device.status().cause == ForceOffCause::kOverSpeed;
    if (tripped) {
      EXPECT_GT(r.velocity_m_s.norm(), 0.5);
    }
  }
  EXPECT_TRUE(tripped);
}

// A step of the intended position with zero intended velocity.
class Step final : public IntendedTrajectory {
 public:
  IntendedSample sample(double t) const override {
    IntendedSample s;
    s.position.x() = t >= 0.1 ? 0.02 : 0.0;
    return s;
  }
  double duration() const override { return 5.0; }
  std::string describe() const override { return "step"; }
};

TEST(HumanOperatorModel, StepResponseSettlesAsStiffnessAndDampingPredict) {
  SimClock clock;
  SimDeviceParameters p;
  HandParameters hand;  // 0.4 kg, 250 N/m, 12 N s/m
  auto human = std::make_shared<HumanOperatorModel>(hand, std::make_unique<Step>());
  SimDevice device(clock, p, human);
  device.open();
  double peak = 0.0, peak_time = 0.0, settled_at = 0.0;
  for (int k = 1; k <= 3000; ++k) {
    clock.advance(kMs);
    const double x = device.read().position_m.x();
    if (x > peak) {
      peak = x;
      peak_time = k * 1e-3;
    }
    if (std::abs(x - 0.02) > 0.02 * 0.02) settled_at = k * 1e-3;
  }
  // Second-order system m x'' + c x' + k x = k x_step with m = device + hand, c = b + d.
  const double m = p.mass_kg + hand.mass_kg, c = p.damping_ns_per_m + hand.damping_ns_per_m,
               k = hand.stiffness_n_per_m;
  const double wn = std::sqrt(k / m), zeta = c / (2 * std::sqrt(k * m)),
               wd = wn * std::sqrt(1 - zeta * zeta);
  const double overshoot = std::exp(-zeta * M_PI / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(peak / 0.02 - 1.0, overshoot, 0.005);
  EXPECT_NEAR(peak_time - 0.1, M_PI / wd, 0.003);
  // 2 % settling: the envelope exp(-zeta wn t) / sqrt(1 - zeta^2) falls below 0.02.
  const double envelope_settling =
      std::log(1.0 / (0.02 * std::sqrt(1 - zeta * zeta))) / (zeta * wn);
  EXPECT_LE(settled_at - 0.1, envelope_settling + 0.005);
  EXPECT_GT(settled_at - 0.1, 0.5 * envelope_settling);
  EXPECT_NEAR(device.read().position_m.x(), 0.02, 1e-6);
}

TEST(HumanOperatorModel, ApproachAndPushRegulatesItsTargetForceAgainstAWall) {
  PushParameters push;
  push.target_force_n = 4.0;
  HumanOperatorModel human(HandParameters{}, push);
  // Drive the model by hand against a rigid "device" at rest that feels 2 N of contact.
  Eigen::Vector3d f =
      human.force(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(human.inContact());
  EXPECT_GE(f.x(), 0.0);
  human.force(1.0, Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d::Zero(),
              Eigen::Vector3d(-2.0, 0, 0));
  EXPECT_TRUE(human.inContact());
  f = human.force(1.0 + push.ramp_s, Eigen::Vector3d(0.03, 0, 0), Eigen::Vector3d::Zero(),
                  Eigen::Vector3d(-4.0, 0, 0));
  EXPECT_NEAR(f.x(), 4.0, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
}

TEST(IntendedTrajectories, VelocitiesAreTheDerivativesOfThePositions) {
  std::vector<std::unique_ptr<IntendedTrajectory>> motions;
  motions.push_back(makeSmoothRandom(7, 0.04, 0.5));
  motions.push_back(makeCircle(0.03, 4.0));
  motions.push_back(makeFigureEight(0.04, 6.0));
  motions.push_back(makeReachSequence(3, 0.05, 1.0, 0.3));
  motions.push_back(makeZigZag(0.05, 2.0, 0.01));
  const double h = 1e-6;
  for (const auto& motion : motions) {
    for (double t = 0.013; t < 9.0; t += 0.37) {
      const Eigen::Vector3d fd =
          (motion->sample(t + h).position - motion->sample(t - h).position) / (2 * h);
      ASSERT_LT((motion->sample(t).velocity - fd).norm(), 1e-6)
          << motion->describe() << " at t = " << t;
    }
    EXPECT_LT(motion->sample(0.0).position.norm(), 1e-12)
        << motion->describe() << " starts at the centre";
  }
}

TEST(IntendedTrajectories, SmoothRandomIsSeededAndBounded) {
  auto a = makeSmoothRandom(3, 0.04, 0.5), b = makeSmoothRandom(3, 0.04, 0.5),
       c = makeSmoothRandom(4, 0.04, 0.5);
  double max_abs = 0.0, difference = 0.0;
  for (double t = 0; t < 60; t += 0.01) {
    EXPECT_EQ(a->sample(t).position, b->sample(t).position);
    difference = std::max(difference, (a->sample(t).position - c->sample(t).position).norm());
    max_abs = std::max(max_abs, a->sample(t).position.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(max_abs, 0.04 + 1e-12);
  EXPECT_GT(max_abs, 0.01);     // it does move
  EXPECT_GT(difference, 0.01);  // another seed is another motion
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

// The wrist: the hand turns the handle steadily at r about z (stiffness k, damping d), the device's
// inertia I and damping b with a rendered torque tau. At steady rotation the handle lags the
// intended angle by (b r - tau) / k.
TEST(SimDevice, TheHandsSteadyTwistLagsByTheDampingLessTheRenderedTorqueOverTheWristStiffness) {
  for (const double tau : {0.0, 0.02}) {
    SimClock clock;
    SimDeviceParameters p;
    p.rotation_inertia_kg_m2 = 2e-4;
    p.rotation_damping_nms_per_rad = 0.01;
    p.specs.renders_torque = true;
    p.specs.max_torque_nm = 0.5;
    auto human = std::make_shared<HumanOperatorModel>(
        HandParameters{},
        std::make_unique<SampledTrajectory>(
            std::vector<SampledTrajectory::Point>{{0.0, Eigen::Vector3d::Zero(), true},
                                                  {10.0, Eigen::Vector3d::Zero(), true}},
            "still"));
    TwistParameters twist;  // 2 N m/rad, 0.05 N m s/rad
    twist.rate_rad_s = 0.3;
    twist.start_s = 0.0;
    twist.duration_s = 5.0;
    human->setTwist(twist);
    SimDevice device(clock, p, human);
    device.open();
    DeviceReading r;
    for (int k = 1; k <= 1500; ++k) {
      device.commandWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, tau));
      clock.advance(kMs);
      r = device.read();
    }
    ASSERT_TRUE(r.has_orientation);
    const Eigen::AngleAxisd turned(r.orientation);
    const double angle = turned.axis().z() > 0 ? turned.angle() : -turned.angle();
    const double lag = (0.01 * 0.3 - tau) / 2.0;
    EXPECT_NEAR(angle, 0.3 * 1.5 - lag, 1e-5) << tau;
    EXPECT_NEAR(r.angular_velocity_rad_s.z(), 0.3, 1e-6);
    EXPECT_NEAR(device.renderedTorque().z(), tau, 1e-15);
  }
  // Without a wrist the handle reads no orientation and renders no torque.
  SimClock clock;
  SimDevice plain(clock, SimDeviceParameters{}, nullptr);
  plain.open();
  plain.commandWrench(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.1));
  clock.advance(kMs);
  EXPECT_FALSE(plain.read().has_orientation);
  EXPECT_EQ(plain.renderedTorque(), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace tether
