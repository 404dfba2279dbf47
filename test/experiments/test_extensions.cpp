// The paper's two proposed extensions end to end in lockstep (operator station, link, robot
// server, simulator): the target acceleration a_d on strokes with abrupt reversals, and the
// orientation target from a device with a wrist. Short motions; the figures are printed.

#include <cstdio>

#include <gtest/gtest.h>

#include "experiments/extension_experiments.hpp"

namespace tether {
namespace {

ExperimentOptions shortOptions() {
  ExperimentOptions o;
  o.warmup_s = 1.0;
  return o;
}

TEST(Extensions, TheTargetAccelerationCutsTheOvershootAfterReversals) {
  const ExperimentOptions o = shortOptions();
  ReversalMotion motion;
  motion.duration_s = 3.0;
  const ReversalResult without = runReversals(o, ControllerMode::kAugmented, false, motion);
  const ReversalResult with = runReversals(o, ControllerMode::kAugmented, true, motion);
  const ReversalResult feedforward = runReversals(o, ControllerMode::kFeedforward, false, motion);
  const ReversalResult feedforward_a = runReversals(o, ControllerMode::kFeedforward, true, motion);
  std::printf(
      "reversals: overshoot %.2f mm with a_d, %.2f mm without; median error augmented + a_d "
      "%.2f mm, feedforward %.2f mm (%.2f mm with a_d), augmented without a_d %.2f mm\n",
      1e3 * with.mean_overshoot_m, 1e3 * without.mean_overshoot_m, 1e3 * with.median_error_m,
      1e3 * feedforward.median_error_m, 1e3 * feedforward_a.median_error_m,
      1e3 * without.median_error_m);
  for (const ReversalResult* r : {&without, &with, &feedforward, &feedforward_a}) {
    EXPECT_FALSE(r->left_running);
    ASSERT_GE(r->overshoots.size(), 3u);
  }
  EXPECT_GT(without.mean_overshoot_m, 0.002);  // the zero-acceleration assumption overshoots
  EXPECT_LE(with.mean_overshoot_m, 0.7 * without.mean_overshoot_m);
  EXPECT_LE(with.median_error_m, 0.8 * feedforward.median_error_m);
  EXPECT_LE(with.median_error_m, 0.8 * feedforward_a.median_error_m);
}

TEST(Extensions, AWristTurnsTheEndEffectorAndThePositionHolds) {
  const ExperimentOptions o = shortOptions();
  OrientationMotion motion;
  motion.duration_s = 3.6;  // three reaches
  const OrientationResult baseline = runOrientation(o, ControllerMode::kBaseline, motion);
  const OrientationResult feedforward = runOrientation(o, ControllerMode::kFeedforward, motion);
  const OrientationResult augmented = runOrientation(o, ControllerMode::kAugmented, motion);
  OrientationMotion position_only = motion;
  position_only.wrist = false;
  const OrientationResult today = runOrientation(o, ControllerMode::kAugmented, position_only);
  std::printf(
      "orientation over the moves: median angle baseline %.4f, feedforward %.4f, augmented "
      "%.4f rad (augmented / baseline %.2f, / feedforward %.2f); position median %.2f mm with "
      "the wrist, %.2f mm without\n",
      baseline.median_angle_rad, feedforward.median_angle_rad, augmented.median_angle_rad,
      augmented.median_angle_rad / baseline.median_angle_rad,
      augmented.median_angle_rad / feedforward.median_angle_rad, 1e3 * augmented.median_position_m,
      1e3 * today.median_position_m);
  for (const OrientationResult* r : {&baseline, &feedforward, &augmented, &today}) {
    EXPECT_FALSE(r->left_running);
  }
  // The turns are followed: well inside the 0.3-0.6 rad they ask for, and better than the held
  // target of the baseline (see README "Orientation and acceleration" for the goals' figures).
  EXPECT_LT(augmented.max_angle_rad, 0.6);
  EXPECT_LT(augmented.median_angle_rad, 0.8 * baseline.median_angle_rad);
  EXPECT_LE(augmented.median_angle_rad, 1.02 * feedforward.median_angle_rad);
  // Position tracking with the orientation on stays within 5 % of the position-only device's.
  EXPECT_LE(augmented.median_position_m, 1.05 * today.median_position_m);
}

}  // namespace
}  // namespace tether
