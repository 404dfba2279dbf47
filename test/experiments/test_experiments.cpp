// The experiments in lockstep: the same seed gives the same numbers (with and without network
// impairment), the link's delays are what the impairment says, the paper's main result holds on a
// short run (augmented beats baseline on free-motion tracking), and the contact criterion fires on
// the traces it describes.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "experiments/experiments.hpp"
#include "experiments/passivity_sweep.hpp"
#include "experiments/results_io.hpp"
#include "experiments/stress_sweep.hpp"

namespace tether {
namespace {

ExperimentOptions shortRun(double seconds) {
  ExperimentOptions o;
  o.free_motion_s = seconds;
  o.seed = 5;
  return o;
}

TEST(Experiments, SameSeedTwiceGivesIdenticalNumbersUnderImpairment) {
  ExperimentOptions o = shortRun(1.5);
  o.impairment.up = parseImpairment("delay=20ms,jitter=5ms,loss=5%,seed=3");
  o.impairment.down = o.impairment.up;
  const FreeMotionResult a = runFreeMotion(o, ControllerMode::kAugmented);
  const FreeMotionResult b = runFreeMotion(o, ControllerMode::kAugmented);
  ASSERT_EQ(a.errors.size(), b.errors.size());
  ASSERT_GT(a.errors.size(), 550u);  // 1.5 s at 400 Hz
  for (std::size_t i = 0; i < a.errors.size(); ++i) ASSERT_EQ(a.errors[i], b.errors[i]) << i;
  EXPECT_EQ(a.median_error_m, b.median_error_m);
  EXPECT_EQ(a.max_error_m, b.max_error_m);
  // Another impairment seed loses other packets: the run differs.
  o.impairment.up.seed = o.impairment.down.seed = 4;
  const FreeMotionResult c = runFreeMotion(o, ControllerMode::kAugmented);
  bool differs = c.errors.size() != a.errors.size();
  for (std::size_t i = 0; !differs && i < a.errors.size(); ++i)
    differs = a.errors[i] != c.errors[i];
  EXPECT_TRUE(differs);
}

TEST(Experiments, RoundTripIsTwiceTheOneWayDelay) {
  // Operator send -> delivered after 40 ms -> applied at the next 2.5 ms WBC tick -> the wrench's
  // echo back after 40 ms -> taken at the next 1 ms haptic tick: 80 ms plus at most 3.5 ms.
  ExperimentOptions o = shortRun(1.0);
  o.warmup_s = 0.5;
  o.impairment.up = parseImpairment("delay=40ms");
  o.impairment.down = o.impairment.up;
  BaseSettings base = loadBaseSettings(o);
  WorldConfig config;
  config.server = base.server;
  config.sim = base.sim;
  config.op = base.op;
  config.impairment = o.impairment;
  config.human = std::make_shared<HumanOperatorModel>(base.op.hand, makeSmoothRandom(1, 0.02, 0.3));
  ExperimentWorld world(std::move(config));
  world.run(1.5);
  const std::vector<TimeNs>& rtt = world.haptic().roundTrips();
  ASSERT_GT(rtt.size(), 100u);
  TimeNs lo = rtt[0], hi = rtt[0];
  for (TimeNs r : rtt) {
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  EXPECT_GE(lo, 80'000'000);
  EXPECT_LE(hi, 83'500'000);
  // Nothing lost, everything delivered that was due.
  const InProcessLinkCounters& c = world.link().counters();
  EXPECT_EQ(c.targets_rejected, 0u);
  EXPECT_GE(c.targets_delivered + 41, c.targets_sent);
  EXPECT_LE(c.targets_delivered, c.targets_sent);
}

TEST(Experiments, AugmentedTracksBetterThanBaselineOnAShortRun) {
  const ExperimentOptions o = shortRun(3.0);
  const FreeMotionResult base = runFreeMotion(o, ControllerMode::kBaseline);
  const FreeMotionResult aug = runFreeMotion(o, ControllerMode::kAugmented);
  std::printf("short free motion: baseline median %.4f m, augmented %.4f m (ratio %.2f)\n",
              base.median_error_m, aug.median_error_m, aug.median_error_m / base.median_error_m);
  EXPECT_LT(aug.median_error_m, 0.5 * base.median_error_m);
  EXPECT_LT(aug.p90_error_m, base.p90_error_m);
  EXPECT_FALSE(aug.left_running);
  EXPECT_EQ(aug.holds, 0u);
}

// ---- the statistics and the contact criterion on synthetic traces ----

TEST(ExperimentStatistics, QuantilesInterpolateBetweenOrderStatistics) {
  const std::vector<double> v = {4.0, 1.0, 3.0, 2.0, 5.0};
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.9), 4.6);  // 0.9 * 4 = 3.6 -> 4 + 0.6 * (5 - 4)
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 5.0);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
  EXPECT_NEAR(standardDeviation({1.0, 3.0}), 1.0, 1e-15);
}

ContactTrial syntheticTrial(const std::function<double(double)>& force) {
  ContactTrial t;
  t.contact = true;
  t.t_contact = 2.0;
  for (int i = 0; i < 800; ++i) {
    const double time = 1.8 + i * 0.0025;
    t.t.push_back(time);
    t.force_n.push_back(force(time - 2.0));
  }
  return t;
}

TEST(ExperimentStatistics, ContactCriterionSeparatesGrowingFromDecayingOscillations) {
  // A steady push with a decaying ring: stable; std is that of the window [0.1, 1.6] s.
  ContactTrial decaying =
      syntheticTrial([](double s) { return 30.0 + 4.0 * std::exp(-3.0 * s) * std::sin(60 * s); });
  judgeContact(decaying);
  EXPECT_FALSE(decaying.unstable) << decaying.why;
  EXPECT_LT(decaying.growth_ratio, 0.2);
  // A constant force has no spread at all.
  ContactTrial steady = syntheticTrial([](double) { return 25.0; });
  judgeContact(steady);
  EXPECT_FALSE(steady.unstable);
  EXPECT_NEAR(steady.force_std_n, 0.0, 1e-12);
  EXPECT_NEAR(steady.mean_force_n, 25.0, 1e-12);
  // A ring of amplitude a has std a / sqrt(2).
  ContactTrial ring =
      syntheticTrial([](double s) { return 30.0 + 2.0 * std::sin(2 * M_PI * 10 * s); });
  judgeContact(ring);
  EXPECT_NEAR(ring.force_std_n, 2.0 / std::sqrt(2.0), 0.01);
  EXPECT_FALSE(ring.unstable);
  // Growing: unstable.
  ContactTrial growing =
      syntheticTrial([](double s) { return 30.0 + 0.5 * std::exp(2.0 * s) * std::sin(60 * s); });
  judgeContact(growing);
  EXPECT_TRUE(growing.unstable);
  EXPECT_EQ(growing.why, "oscillation grows");
  // Two separations: unstable.
  ContactTrial bouncing = syntheticTrial([](double) { return 10.0; });
  bouncing.contact_losses = 2;
  judgeContact(bouncing);
  EXPECT_TRUE(bouncing.unstable);
}

TEST(ExperimentStatistics, ATapAndASlideAreJudgedByTheirOwnCriteria) {
  auto grows = [](double s) {
    return 30.0 + 0.5 * std::exp(2.0 * s) * std::sin(60 * s);
  };
  // A slide's force changes along its stroke: only lost contact makes it unstable.
  ContactTrial slide = syntheticTrial(grows);
  slide.task = ContactTask::kSlide;
  judgeContact(slide);
  EXPECT_FALSE(slide.unstable) << slide.why;
  slide.contact_losses = 2;
  judgeContact(slide);
  EXPECT_TRUE(slide.unstable);
  // A tap leaves the surface by design: a strike and one rebound are fine, a third strike is not.
  ContactTrial tap = syntheticTrial([](double) { return 10.0; });
  tap.task = ContactTask::kTap;
  tap.contact_losses = 2;
  tap.strikes = 2;
  judgeContact(tap);
  EXPECT_FALSE(tap.unstable) << tap.why;
  tap.strikes = 3;
  judgeContact(tap);
  EXPECT_TRUE(tap.unstable);
  EXPECT_EQ(tap.why, "struck 3 times");
}

TEST(ExperimentStatistics, HoldStdLeavesTheBuildUpOutAndKeepsTheRing) {
  // A force build-up (0 -> 30 N over 0.3 s) then a steady push: the headline std of the window
  // [0.1, 1.6] holds the build-up's last 0.2 s, the hold std over [0.6, 1.6] nothing.
  ContactTrial build_up =
      syntheticTrial([](double s) { return 30.0 * std::clamp(s / 0.3, 0.0, 1.0); });
  judgeContact(build_up);
  EXPECT_GT(build_up.force_std_n, 3.0);
  EXPECT_NEAR(build_up.hold_std_n, 0.0, 1e-9);
  // A ring of amplitude 2 N at 10 Hz in the hold: std 2 / sqrt(2) there (10 whole periods).
  ContactTrial ring = syntheticTrial([](double s) {
    return 30.0 * std::clamp(s / 0.3, 0.0, 1.0) + 2.0 * std::sin(2 * M_PI * 10 * s);
  });
  judgeContact(ring);
  EXPECT_NEAR(ring.hold_std_n, 2.0 / std::sqrt(2.0), 0.01);
  // A slow drift (a line) in the hold is not oscillation.
  ContactTrial drift = syntheticTrial([](double s) { return 20.0 + 3.0 * s; });
  judgeContact(drift);
  EXPECT_NEAR(drift.hold_std_n, 0.0, 1e-9);
  EXPECT_GT(drift.force_std_n, 1.0);
}

TEST(ExperimentContact, IntoSurfaceStrikesTheFaceWhereTheGeometrySays) {
  // The hand's goal runs at the approach speed (seed 1: 0.1 m/s x (0.8 + 0.4 u)) through the
  // block's face 8 +- 1 cm ahead of the end effector (2.67 cm of device travel at x 3). The tool
  // touches the face about when the intended point crosses it, then holds a push of a few N at the
  // device (tens of N at the robot), stable.
  ExperimentOptions o = shortRun(1.0);
  const ContactTrial t = runContactTrial(o, ControllerMode::kAugmented, 1);
  ASSERT_TRUE(t.contact);
  EXPECT_FALSE(t.unstable) << t.why;
  const double fastest = 0.07 / 3.0 / 0.12, slowest = 0.09 / 3.0 / 0.08;
  EXPECT_GT(t.t_contact, fastest);
  EXPECT_LT(t.t_contact, slowest + 0.3);  // + the robot's tracking lag
  EXPECT_GT(t.mean_force_n, 10.0);
  EXPECT_LT(t.mean_force_n, 60.0);
  EXPECT_LE(t.contact_losses, 1);  // the impact may bounce once (the criterion: twice)
  // The scripted felt-contact ramp of operator.yaml also touches and stays.
  o.contact_push = ContactPush::kFeltContactRamp;
  o.contact_approach_speed_m_s =
      0.0;  // operator.yaml's own approach (0.03 m/s), as it was made for
  const ContactTrial r = runContactTrial(o, ControllerMode::kAugmented, 1);
  ASSERT_TRUE(r.contact);
  EXPECT_FALSE(r.unstable) << r.why;
  EXPECT_EQ(parseContactPush("felt_contact_ramp"), ContactPush::kFeltContactRamp);
  EXPECT_THROW(parseContactPush("ramp"), std::invalid_argument);
}

TEST(StressSweep, CellsCoverTheGridAndThePlotHasOneLinePerProfile) {
  const std::vector<SweepCell> cells = sweepCells(true);
  // 5 delays x 2 jitters x 3 losses, 2 burst cells, 5 one-port and 5 two-port cells.
  ASSERT_EQ(cells.size(), 42u);
  std::map<std::string, std::vector<double>> delays_of;
  int passivity = 0;
  for (const SweepCell& c : cells) {
    EXPECT_EQ(c.impairment.up.delay, static_cast<TimeNs>(std::llround(c.delay_s * 1e9))) << c.name;
    EXPECT_EQ(c.impairment.down.delay, c.impairment.up.delay);
    delays_of[c.profile].push_back(c.delay_s);
    passivity += c.passivity == PassivityLayer::kOnePort ? 1 : 0;
    EXPECT_EQ(c.passivity == PassivityLayer::kOnePort,
              c.profile.find("passivity on") != std::string::npos);
  }
  EXPECT_EQ(passivity, 5);
  ASSERT_EQ(delays_of.size(), 9u);  // 6 jitter/loss profiles, bursts, one-port, two-port
  EXPECT_EQ(delays_of["no jitter, no loss, two-port"],
            (std::vector<double>{0.0, 0.01, 0.025, 0.05, 0.1}));
  EXPECT_EQ(delays_of["no jitter, no loss, passivity on"],
            (std::vector<double>{0.0, 0.01, 0.025, 0.05, 0.1}));
  EXPECT_EQ(delays_of["jitter 20 ms, loss 5 %"],
            (std::vector<double>{0.0, 0.01, 0.025, 0.05, 0.1}));
  EXPECT_EQ(delays_of["Gilbert-Elliott bursts"], (std::vector<double>{0.025, 0.05}));
  // The figure: a PNG next to the table.
  std::vector<SweepRow> rows;
  for (const SweepCell& c : cells) {
    SweepRow r;
    r.cell = c;
    r.median_error_m = 0.001 + 0.1 * c.delay_s;
    r.force_std_n = c.passivity != PassivityLayer::kOff ? 5.0 : 40.0 * c.delay_s;
    rows.push_back(r);
  }
  const std::string path = ::testing::TempDir() + "tether_sweep_test.png";
  std::remove(path.c_str());
  saveSweepPlot(rows, path);
  std::ifstream png(path, std::ios::binary);
  ASSERT_TRUE(png.good());
  char signature[8] = {};
  png.read(signature, 8);
  EXPECT_EQ(std::string(signature + 1, 3), "PNG");
  EXPECT_THROW(saveSweepPlot(rows, "/nonexistent-dir/sweep.png"), std::runtime_error);
}

TEST(ExperimentPassivity, TwoPortKeepsA100msContactStableAndItsDriftReturnsAfterRelease) {
  // Without a layer this contact bounces off the block (docs/RESULTS.md); with the two-port layer
  // the trial is stable, the applied target lags the operator's while in contact (the robot's
  // controller held it), and 1 s after the tool leaves the block the lag is under 1 mm.
  ExperimentOptions o = shortRun(1.0);
  o.impairment.up = parseImpairment("delay=100ms");
  o.impairment.down = o.impairment.up;
  o.contact_release = true;
  o.passivity = PassivityLayer::kOff;
  const ContactTrial off = runContactTrial(o, ControllerMode::kAugmented, 1);
  o.passivity = PassivityLayer::kTwoPort;
  const ContactTrial on = runContactTrial(o, ControllerMode::kAugmented, 1);
  EXPECT_TRUE(off.unstable) << off.why;
  EXPECT_FALSE(on.unstable) << on.why;
  EXPECT_LT(on.force_std_n, 0.5 * off.force_std_n);
  EXPECT_EQ(off.drift_max_m, 0.0);  // no layer, no drift: the target is applied as received
  EXPECT_GT(on.drift_max_m, 5e-3);
  ASSERT_TRUE(on.released);
  EXPECT_LT(on.drift_after_release_m, 1e-3);
  EXPECT_GT(on.mean_force_n, 5.0);  // it still pushes
  EXPECT_TRUE(std::isfinite(on.transparency));
}

TEST(ExperimentPassivity, TheTableHasEveryDelayVariantAndLayerAndItsRatios) {
  const std::vector<PassivityCell> cells = passivityCells(true);
  ASSERT_EQ(cells.size(), 42u);  // 7 delays x 2 variants x 3 layers
  std::vector<PassivityRow> rows;
  for (const PassivityCell& c : cells) {
    EXPECT_EQ(c.impairment.up.delay, c.delay_ms * 1'000'000LL);
    EXPECT_EQ(c.impairment.up.loss, c.impaired ? 0.05 : 0.0);
    EXPECT_EQ(c.impairment.down.delay, c.impairment.up.delay);
    PassivityRow r;
    r.cell = c;
    r.mean_force_std_n = 1.0 + c.delay_ms + (c.layer == PassivityLayer::kTwoPort ? 1.0 : 0.0);
    r.free_median_error_m = 0.001 * (1 + c.delay_ms) * (c.layer == PassivityLayer::kOff ? 1 : 2);
    rows.push_back(r);
  }
  compareRows(rows);
  for (const PassivityRow& r : rows) {
    const double undelayed = 1.0 + (r.cell.layer == PassivityLayer::kTwoPort ? 1.0 : 0.0);
    EXPECT_DOUBLE_EQ(r.force_std_ratio, r.mean_force_std_n / undelayed);
    EXPECT_DOUBLE_EQ(r.free_error_ratio, r.cell.layer == PassivityLayer::kOff ? 1.0 : 2.0);
  }
  const std::string table = passivityTableMarkdown(rows);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 44);  // header, rule, 42 rows
  EXPECT_NE(table.find("| 200 ms | 10 ms, 5 % | two_port |"), std::string::npos);
}

TEST(ExperimentPassivity, TwoPortLeavesUndelayedFreeMotionWithinFivePercent) {
  ExperimentOptions o = shortRun(3.0);
  const FreeMotionResult off = runFreeMotion(o, ControllerMode::kAugmented);
  o.passivity = PassivityLayer::kTwoPort;
  const FreeMotionResult on = runFreeMotion(o, ControllerMode::kAugmented);
  EXPECT_NEAR(on.median_error_m / off.median_error_m, 1.0, 0.05);
}

TEST(ExperimentStatistics, DurationsParseWithUnits) {
  EXPECT_DOUBLE_EQ(parseDurationSeconds("14ms", "--mpc-latency"), 0.014);
  EXPECT_DOUBLE_EQ(parseDurationSeconds("0.02", "--mpc-latency"), 0.02);
  EXPECT_DOUBLE_EQ(parseDurationSeconds("500us", "--mpc-latency"), 0.0005);
  EXPECT_THROW(parseDurationSeconds("14 parsecs", "--mpc-latency"), std::invalid_argument);
  EXPECT_THROW(parseDurationSeconds("abc", "--mpc-latency"), std::invalid_argument);
}

}  // namespace
}  // namespace tether
