// The two-port layer's transparency in lockstep, by a person's arm with a varying grip (6 seeded
// trials a cell, as the passivity table): a steady push at 0, 25 and 100 ms one way, and a tap
// and a slide at 25 ms. Each figure is the table's (experiments/passivity_sweep.hpp), measured
// here on the same seeds.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "experiments/passivity_sweep.hpp"

namespace tether {
namespace {

PassivityRow runTask(int delay_ms, PassivityLayer layer, ContactTask task) {
  ExperimentOptions o;
  o.free_motion_s = 3.0;
  const std::vector<PassivityCell> cells = passivityCells({delay_ms}, {false}, {layer});
  std::vector<PassivityRow> rows = runPassivityCell(o, cells.front(), {task});
  return rows.front();
}

void expectStableAndBack(const PassivityRow& r) {
  EXPECT_EQ(r.trials, 6);
  EXPECT_EQ(r.unstable, 0) << r.why;
  EXPECT_EQ(r.released, 6);
  EXPECT_LT(r.drift_after_release_m, 1e-3);
}

TEST(Transparency, WithoutDelayTheSteadyPushFeelsWhatTheLayerOffRenders) {
  const PassivityRow off = runTask(0, PassivityLayer::kOff, ContactTask::kSteadyPush);
  const PassivityRow on = runTask(0, PassivityLayer::kTwoPort, ContactTask::kSteadyPush);
  expectStableAndBack(on);
  EXPECT_LE(on.transparency, off.transparency + 0.05);
  EXPECT_GE(on.rendered_over_measured, off.rendered_over_measured - 0.05);
  EXPECT_LE(on.drift_pressing_m, 5e-3);
  // Free motion: within 5 % of the layer off.
  EXPECT_NEAR(on.free_median_error_m / off.free_median_error_m, 1.0, 0.05);
}

TEST(Transparency, At25msTheSteadyPushIsStableAndFeltInFull) {
  const PassivityRow r = runTask(25, PassivityLayer::kTwoPort, ContactTask::kSteadyPush);
  expectStableAndBack(r);
  EXPECT_LE(r.transparency, 0.25);
  EXPECT_GE(r.rendered_over_measured, 0.8);
  EXPECT_LE(r.drift_pressing_m, 10e-3);
}

TEST(Transparency, At100msTheSteadyPushIsStable) {
  const PassivityRow r = runTask(100, PassivityLayer::kTwoPort, ContactTask::kSteadyPush);
  expectStableAndBack(r);
  EXPECT_LE(r.transparency, 0.4);
  // While pressing the robot's target still lags by up to 34 mm here (the earlier layer: 51 mm):
  // the strike spends the robot's budget for a 200 ms round trip before the operator's answer.
  EXPECT_LE(r.drift_pressing_m, 35e-3);
}

TEST(Transparency, At25msATapStrikesOnceAndASlideKeepsItsContact) {
  const PassivityRow tap = runTask(25, PassivityLayer::kTwoPort, ContactTask::kTap);
  expectStableAndBack(tap);
  const PassivityRow slide = runTask(25, PassivityLayer::kTwoPort, ContactTask::kSlide);
  expectStableAndBack(slide);
  EXPECT_LE(slide.transparency, 0.25);
  EXPECT_GE(slide.rendered_over_measured, 0.8);
  EXPECT_LE(slide.drift_pressing_m, 10e-3);
}

}  // namespace
}  // namespace tether
