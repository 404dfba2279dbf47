// The delay-aware contact shaping (teleop/contact_shaping.hpp) against its first-order lag, and
// the simulated arm's varying grip (human/human_operator.hpp).

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "operator_station/human/human_operator.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "operator_station/teleop/contact_shaping.hpp"

namespace tether {
namespace {

const Eigen::Vector3d kPush(-20.0, 0.0, 0.0);  // the robot pushes back along -x

TEST(ContactShaping, WithoutDelayOrWithoutContactTheTargetPassesAsItIs) {
  ContactShaping shaping({});
  Eigen::Vector3d x, v;
  const Eigen::Vector3d x_d(0.3, 0.1, 0.2), v_d(0.2, 0.0, 0.0);
  shaping.update(x_d, v_d, kPush, 0.004, 1e-3, x, v);  // a 4 ms round trip: the loop's own
  EXPECT_EQ(x, x_d);
  EXPECT_EQ(v, v_d);
  shaping.update(x_d, v_d, Eigen::Vector3d(0.5, 0, 0), 0.1, 1e-3, x, v);  // no contact
  EXPECT_EQ(x, x_d);
  EXPECT_EQ(v, v_d);
}

TEST(ContactShaping, InContactTheTargetFollowsAStepAlongTheForceThroughTheLag) {
  ContactShapingParameters p;
  const double round_trip = 0.1, dt = 1e-3;
  ContactShaping shaping(p);
  Eigen::Vector3d x, v;
  // The hand steps 1 cm into the surface (and 2 cm along it) in one tick, then holds.
  const Eigen::Vector3d step(0.01, 0.02, 0.0);
  shaping.update(step, step / dt, kPush, round_trip, dt, x, v);
  EXPECT_NEAR(x.y(), 0.02, 1e-12);  // across the force: at once
  const double corner = p.phase_rad / (2.0 * std::numbers::pi * round_trip);
  const double tau = 1.0 / (2.0 * std::numbers::pi * corner);
  const int ticks = static_cast<int>(std::lround(tau / dt));
  for (int n = 1; n < ticks; ++n)
    shaping.update(step, Eigen::Vector3d::Zero(), kPush, round_trip, dt, x, v);
  // After one time constant: 1 - 1/e of the step along the force (the discrete lag within 1 %).
  EXPECT_NEAR(x.x() / 0.01, 1.0 - std::exp(-1.0), 0.01);
  EXPECT_NEAR(x.y(), 0.02, 1e-12);
  // Its velocity is the lag's: the corner times what is left.
  EXPECT_NEAR(v.x(), 2.0 * std::numbers::pi * corner * (0.01 - x.x()), 1e-6);
  // Out of contact the rest returns at release_hz: within 0.5 s, all of it.
  for (int n = 0; n < 500; ++n) {
    shaping.update(step, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), round_trip, dt, x, v);
  }
  EXPECT_NEAR(x.x(), 0.01, 1e-9);
}

TEST(ContactShaping, RefusesParametersThatMeanNothing) {
  ContactShapingParameters p;
  p.phase_rad = 0.0;
  EXPECT_THROW(ContactShaping{p}, std::invalid_argument);
}

TEST(HumanArm, TheGripWandersInItsRangeAndScalesStiffnessAndDamping) {
  const HandParameters arm = humanArmHand(4);
  auto still = [] {
    return std::make_unique<SampledTrajectory>(
        std::vector<SampledTrajectory::Point>{{0.0, Eigen::Vector3d::Zero(), true},
                                              {60.0, Eigen::Vector3d::Zero(), true}},
        "still");
  };
  HumanOperatorModel a(arm, still()), b(arm, still()), other(humanArmHand(5), still());
  double lo = 1e9, hi = 0.0;
  bool differs = false;
  for (double t = 0.0; t < 20.0; t += 0.01) {
    const double g = a.gripFactor(t);
    lo = std::min(lo, g);
    hi = std::max(hi, g);
    ASSERT_EQ(g, b.gripFactor(t));  // the same seed, the same grip
    differs = differs || std::abs(g - other.gripFactor(t)) > 0.1;
    // 1 cm off its intent and still: the hand pulls with its stiffness times the grip.
    const Eigen::Vector3d f =
        a.force(t, Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    ASSERT_NEAR(f.x(), -arm.stiffness_n_per_m * g * 0.01, 1e-12);
    const Eigen::Vector3d d =
        a.force(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero());
    ASSERT_NEAR(d.x(), -arm.damping_ns_per_m * g * 0.1, 1e-12);
  }
  EXPECT_GE(lo, arm.grip_min);
  EXPECT_LE(hi, arm.grip_max);
  EXPECT_GT(hi - lo, 0.5 * (arm.grip_max - arm.grip_min));  // it does wander
  EXPECT_TRUE(differs);
  // A constant grip (operator.yaml's hand) is exactly its parameters.
  HumanOperatorModel plain(HandParameters{}, still());
  EXPECT_EQ(plain.gripFactor(3.7), 1.0);
}

}  // namespace
}  // namespace tether
