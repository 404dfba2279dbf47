// Walking while teleoperating in lockstep through the whole system (the operator station's
// simulated device and hand, the link, the robot server, the simulator), the goals in short form:
// the rate band drives the base 2 m out and back at 0.3 m/s with the end effector on the target;
// seeded random targets up to 2 m away (two of the experiment's twenty) walk the robot without a
// fall; walking to the block and pushing it at 25 ms one way stays stable. Every figure is the
// simulator's ground truth.

#include <cstdio>

#include <gtest/gtest.h>

#include "experiments/fetch.hpp"
#include "experiments/walk_and_push.hpp"

namespace tether {
namespace {

TEST(Walking, TheRateBandDrivesTwoMetresOutAndBackWithinTwentySecondsTheHandOnTheTarget) {
  const ExperimentOptions o;
  const FetchResult r = runFetch(o, ControllerMode::kAugmented, true, FetchDrive::kRateBand);
  std::printf(
      "rate band: target reach %.3f m, base travel %.3f m at up to %.3f m/s; walking %.1f s, "
      "error median %.4f m, p90 %.4f m; back within 3 cm, standing, %.2f s after the hand set "
      "off; slip %.4f m\n",
      r.target_reach_m, r.base_travel_m, r.base_speed_m_s, r.walking_s, r.walking_median_m,
      r.walking_p90_m, r.back_at_s, r.max_slip_m);
  // The excursion: the target 2 m out with the hand in a 7.5 cm workspace, the base after it.
  EXPECT_GE(r.target_reach_m, 2.0);
  EXPECT_GT(r.base_travel_m, 1.8);
  EXPECT_GT(r.walking_s, 10.0);
  // While the base walks at the band's 0.3 m/s the end effector keeps on the target.
  EXPECT_LE(r.walking_median_m, 0.02);
  EXPECT_LE(r.walking_p90_m, 0.04);
  // And back, standing within 3 cm of the start, in 20 s.
  EXPECT_LE(r.back_at_s, 20.0);
  EXPECT_LT(r.back_error_m, 0.03);
  EXPECT_FALSE(r.fell);
  EXPECT_LT(r.max_slip_m, 0.02);
  EXPECT_EQ(r.mpc_failures, 0u);
}

TEST(Walking, SeededRandomTargetsUpToTwoMetresAwayWalkTheRobotWithoutAFall) {
  const ExperimentOptions o;  // seed 1: the first two of the experiment's twenty
  const std::vector<WalkTrialResult> trials = runWalkTrials(o, 2);
  ASSERT_EQ(trials.size(), 2u);
  for (const WalkTrialResult& t : trials) {
    SCOPED_TRACE(::testing::Message() << t.distance_m << " m at " << t.bearing_rad << " rad");
    EXPECT_FALSE(t.fell);
    EXPECT_LT(t.max_slip_m, 0.02);
    EXPECT_TRUE(t.standing_at_end);
    EXPECT_LT(t.end_error_m, 0.03);
    EXPECT_GT(t.base_travel_m, 0.2);  // it walked (turning first: behind is 0.6 m off at -2.3 rad)
  }
}

TEST(Walking, WalkingToTheBlockAndPushingItAt25msOneWayStaysStable) {
  ExperimentOptions o;
  o.passivity = PassivityLayer::kTwoPort;
  o.impairment.up.delay = o.impairment.down.delay = secondsToNs(0.025);
  o.contact_trials = 2;
  const WalkAndPushResult r = runWalkAndPush(o, ControllerMode::kAugmented);
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.unstable_trials, 0);
  for (const WalkAndPushTrial& t : r.trials) {
    SCOPED_TRACE(::testing::Message() << "seed " << t.seed << ": " << t.contact.why);
    std::printf(
        "walk and push, seed %llu: walked %.3f m, arrived at %.2f s, walking error median %.4f m; "
        "push %.2f N measured, %.3f of it rendered, force std %.3f N\n",
        static_cast<unsigned long long>(t.seed), t.walked_m, t.arrived_s, t.walking_median_m,
        t.contact.mean_force_n, t.contact.rendered_over_measured, t.contact.force_std_n);
    EXPECT_TRUE(t.arrived);
    EXPECT_GT(t.walked_m, 1.5);  // the block was 2 m beyond the arm
    EXPECT_TRUE(t.contact.contact);
    EXPECT_FALSE(t.contact.unstable);
    EXPECT_GT(t.contact.t_contact, t.arrived_s);  // the push touched it, not the walk
    EXPECT_GT(t.contact.mean_force_n, 2.0);       // a push worth the name, felt
    EXPECT_GT(t.contact.rendered_over_measured, 0.5);
    EXPECT_FALSE(t.fell);
    EXPECT_LT(t.max_slip_m, 0.02);
  }
}

}  // namespace
}  // namespace tether
