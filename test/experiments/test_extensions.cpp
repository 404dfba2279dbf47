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

TEST(Extensions, AWristTurnsTheEndEffectorAndAPositionOnlyDeviceIsUnchanged) {
  // The reaches start with the wrist bent away from its singularity (kWristBentProfile): from the
  // shipped posture, 0.23 rad from it, the turns ask more joint speed than the wrist has, and the
  // MPC's own trade-off swamps what K_aug adds (README "Orientation and acceleration").
  const ExperimentOptions o = shortOptions();
  OrientationMotion motion;
  motion.duration_s = 3.6;  // three reaches
  const OrientationResult baseline = runOrientation(o, ControllerMode::kBaseline, motion);
  const OrientationResult feedforward = runOrientation(o, ControllerMode::kFeedforward, motion);
  const OrientationResult augmented = runOrientation(o, ControllerMode::kAugmented, motion);
  OrientationMotion position_only = motion;
  position_only.wrist = false;
  const OrientationResult on = runOrientation(o, ControllerMode::kAugmented, position_only);
  position_only.augment_orientation = false;
  const OrientationResult off = runOrientation(o, ControllerMode::kAugmented, position_only);
  std::printf(
      "orientation over the moves: median angle baseline %.4f, feedforward %.4f, augmented "
      "%.4f rad (augmented / baseline %.2f, / feedforward %.2f); position median %.2f mm with "
      "the wrist, %.4f mm without it (orientation block on, x %.2f), %.4f mm (block off)\n",
      baseline.median_angle_rad, feedforward.median_angle_rad, augmented.median_angle_rad,
      augmented.median_angle_rad / baseline.median_angle_rad,
      augmented.median_angle_rad / feedforward.median_angle_rad, 1e3 * augmented.median_position_m,
      1e3 * on.median_position_m, augmented.median_position_m / on.median_position_m,
      1e3 * off.median_position_m);
  for (const OrientationResult* r : {&baseline, &feedforward, &augmented, &on, &off}) {
    EXPECT_FALSE(r->left_running);
  }
  // The goals against the held target of the baseline and against feed-forward: K_aug on
  // (theta_d, omega_d) answers each new sample at the WBC's rate.
  EXPECT_LE(augmented.median_angle_rad, 0.3 * baseline.median_angle_rad);
  EXPECT_LE(augmented.median_angle_rad, 0.8 * feedforward.median_angle_rad);
  EXPECT_LT(augmented.max_angle_rad, 0.02);  // the turns asked for are 0.3-1.2 rad
  // The position while the wrist turns: within 5 % of the position-only device's
  // (ee_position_target_weight holds it against the orientation's pull on the joints).
  EXPECT_LE(augmented.median_position_m, 1.05 * on.median_position_m);
  // A device without a wrist: the same figures whether the server has the orientation block.
  EXPECT_EQ(on.median_position_m, off.median_position_m);
  EXPECT_EQ(on.p90_position_m, off.p90_position_m);
}

}  // namespace
}  // namespace tether
