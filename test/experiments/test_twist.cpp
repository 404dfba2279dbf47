// The twist against a contact in lockstep (experiments/twist_contact.hpp): at 25 ms one way with
// the two-port layer's rotational axes, 6 seeded trials, every contact stays stable and the
// operator feels the torque about the tool point the robot measures (within 20 %). And the
// torque's instability criterion on synthetic traces.

#include <cmath>

#include <gtest/gtest.h>

#include "experiments/twist_contact.hpp"

namespace tether {
namespace {

TEST(Twist, At25msWithTheRotationalAxesTheTwistIsStableAndItsTorqueFelt) {
  ExperimentOptions o;
  o.passivity = PassivityLayer::kTwoPort;
  o.impairment.up.delay = o.impairment.down.delay = secondsToNs(0.025);
  const TwistResult r = runTwist(o, ControllerMode::kAugmented);
  ASSERT_EQ(r.trials.size(), 6u);
  EXPECT_EQ(r.unstable_trials, 0);
  for (const TwistTrial& t : r.trials) {
    SCOPED_TRACE(::testing::Message() << "seed " << t.seed << ": " << t.why);
    EXPECT_TRUE(t.contact);
    EXPECT_FALSE(t.unstable);
    // A torque worth feeling (the wrist renders 0.5 x it), and felt as measured.
    EXPECT_GT(t.measured_torque_nm, 0.02);
    EXPECT_NEAR(t.rendered_over_measured, 1.0, 0.2);
  }
  std::printf("twist at 25 ms: torque %.3f N m, rendered/measured %.3f (worst %.3f)\n",
              r.mean_measured_torque_nm, r.mean_rendered_over_measured,
              r.worst_rendered_over_measured);
}

TEST(Twist, AGrowingTorqueOscillationIsUnstableASteadyOneIsNot) {
  const auto trial = [](double growth) {
    TwistTrial t;
    t.contact = t.force.contact = true;
    t.window_begin = t.force.window_begin = 1.0;
    t.window_end = t.force.window_end = 2.5;
    for (int i = 0; i <= 1200; ++i) {
      const double s = 0.0025 * i;
      t.t.push_back(s);
      const double amplitude = 0.04 * std::exp(growth * (s - 1.0));
      t.torque_nm.push_back(0.2 + amplitude * std::sin(2 * M_PI * 8 * s));
      t.force.t.push_back(s);
      t.force.force_n.push_back(10.0);
    }
    judgeTwist(t);
    return t;
  };
  const TwistTrial steady = trial(0.0);
  EXPECT_FALSE(steady.unstable) << steady.why;
  EXPECT_NEAR(steady.torque_growth, 1.0, 0.05);
  const TwistTrial growing = trial(1.5);  // x 9.5 over the window: last 0.5 s ~ 4.5 x the first
  EXPECT_TRUE(growing.unstable);
  EXPECT_EQ(growing.why, "torque oscillation grows");
  EXPECT_GT(growing.torque_growth, 3.0);
}

}  // namespace
}  // namespace tether
