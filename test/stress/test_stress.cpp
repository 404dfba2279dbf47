// The experiments under network impairment, short cells (the whole sweep: deploy/stress.sh).
// Per cell: the round trip is the configured delay both ways, the up link loses what it should,
// the robot keeps following (no hold while packets keep coming). Whether the contact stays stable
// is a finding, printed and written to the sweep's table, not asserted: without the passivity
// layer the augmented mode's contact is not stable at these delays (docs/RESULTS.md). With the
// one-port layer on (energy bounding) it is, at 100 ms each way, and with the two-port layer:
// that is asserted.

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "experiments/stress_sweep.hpp"

namespace tether {
namespace {

ExperimentOptions cellOptions() {
  ExperimentOptions o;
  o.free_motion_s = 3.0;
  o.seed = 2;
  return o;
}

void expectCell(const SweepRow& r, double one_way_s, double jitter_s, double loss_lo,
                double loss_hi, bool expect_no_holds) {
  std::printf(
      "%s: median %.4f m, p90 %.4f m, rtt %.1f ms, up loss %.1f %%, force std %.3f N, "
      "peak %.1f N, holds %llu, %s\n",
      r.cell.name.c_str(), r.median_error_m, r.p90_error_m, r.rtt_median_s * 1e3,
      r.up_loss_ratio * 100, r.force_std_n, r.peak_force_n,
      static_cast<unsigned long long>(r.holds), r.stable ? "stable" : r.why.c_str());
  // Round trip: 2 x delay, plus the WBC tick (2.5 ms) and the haptic tick (1 ms) of waiting,
  // plus the jitter (uniform +- jitter each way, the median of the sum near 0).
  EXPECT_GE(r.rtt_median_s, 2 * one_way_s - jitter_s - 1e-9);
  EXPECT_LE(r.rtt_median_s, 2 * one_way_s + 0.0035 + jitter_s);
  EXPECT_GE(r.up_loss_ratio, loss_lo);
  EXPECT_LE(r.up_loss_ratio, loss_hi);
  EXPECT_TRUE(r.tracking_stable) << r.why;
  if (expect_no_holds) {
    EXPECT_EQ(r.holds, 0u);
  }
  EXPECT_LT(r.median_error_m, 0.05);
  EXPECT_TRUE(std::isfinite(r.force_std_n));
}

TEST(StressShort, FiftyMillisecondsEachWay) {
  const std::vector<SweepCell> cells = sweepCells(false);
  expectCell(runSweepCell(cellOptions(), cells[0], ControllerMode::kAugmented), 0.050, 0.0, 0.0,
             0.0, true);
}

TEST(StressShort, JitterAndFivePercentLoss) {
  const std::vector<SweepCell> cells = sweepCells(false);
  expectCell(runSweepCell(cellOptions(), cells[1], ControllerMode::kAugmented), 0.025, 0.020, 0.035,
             0.065, true);
}

TEST(StressShort, GilbertElliottBursts) {
  const std::vector<SweepCell> cells = sweepCells(false);
  // P(bad) = 0.001 / (0.001 + 0.05) = 2 %, all lost there, in bursts of 20 packets on average:
  // over 4000 packets a handful of bursts, so the ratio spreads widely around 2 %; a rare burst
  // beyond the 100 ms target deadline is a legitimate hold.
  expectCell(runSweepCell(cellOptions(), cells[2], ControllerMode::kAugmented), 0.010, 0.0, 0.002,
             0.08, false);
}

TEST(StressShort, PassivityKeepsTheContactAtHundredMilliseconds) {
  const std::vector<SweepCell> cells = sweepCells(false);
  ASSERT_EQ(cells[3].passivity, PassivityLayer::kOnePort);
  const SweepRow on = runSweepCell(cellOptions(), cells[3], ControllerMode::kAugmented);
  expectCell(on, 0.100, 0.0, 0.0, 0.0, true);
  // Energy bounding: the observed port energy never below zero, and the contact holds.
  EXPECT_GE(on.min_passivity_energy_j, -1e-9);
  EXPECT_TRUE(on.contact_stable) << on.why;
  EXPECT_LE(on.contact_losses, 1);
}

TEST(StressShort, TwoPortKeepsTheContactAtHundredMilliseconds) {
  const std::vector<SweepCell> cells = sweepCells(false);
  ASSERT_EQ(cells[4].passivity, PassivityLayer::kTwoPort);
  const SweepRow on = runSweepCell(cellOptions(), cells[4], ControllerMode::kAugmented);
  expectCell(on, 0.100, 0.0, 0.0, 0.0, true);
  EXPECT_TRUE(on.contact_stable) << on.why;
  EXPECT_LE(on.contact_losses, 1);
}

}  // namespace
}  // namespace tether
