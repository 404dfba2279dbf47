#pragma once
// The network-impairment sweep: the experiments in lockstep under one-way delay
// (0, 10, 25, 50, 100 ms each way), jitter (0, 20 ms), loss (0, 1, 5 %) and a Gilbert-Elliott
// burst profile. Per cell: free-motion tracking error, one contact trial's force std, the
// watchdog holds, and whether it stayed stable. The passivity cells (delay alone, the one-port
// or the two-port layer on) give the delay lines with each layer.

#include <string>
#include <vector>

#include "experiments/experiments.hpp"

namespace tether {

struct SweepCell {
  std::string name;  // the --impair string, applied to both directions
  LinkImpairment impairment;
  PassivityLayer passivity = PassivityLayer::kOff;
  double delay_s = 0.0;  // one way
  std::string profile;   // what the cell adds to the delay: "no jitter, no loss", ... (plot line)
};

/// Every cell of the sweep (full) or the short CI subset.
std::vector<SweepCell> sweepCells(bool full);

struct SweepRow {
  SweepCell cell;
  ControllerMode mode = ControllerMode::kAugmented;
  double median_error_m = 0.0, p90_error_m = 0.0;
  double force_std_n = 0.0, peak_force_n = 0.0;
  std::uint64_t holds = 0;              // server holds (target deadline) over both runs
  std::uint64_t fade_ticks = 0;         // operator feedback watchdog ticks (free motion)
  double up_loss_ratio = 0.0;           // measured on the up link (free motion)
  double rtt_median_s = 0.0;            // operator round trip (free motion)
  int contact_losses = 0;               // the contact trial's separations in the window
  double min_passivity_energy_j = 0.0;  // the contact trial's (passivity cells)
  bool tracking_stable = true;  // free motion: kept running (or held on the watchdog), bounded
  bool contact_stable = true;   // the contact trial passed judgeContact()
  bool stable = true;           // both
  std::string why;              // when not stable
};

/// Runs one cell: free motion for options.free_motion_s and one contact trial (options.seed).
SweepRow runSweepCell(const ExperimentOptions& options, const SweepCell& cell, ControllerMode mode);

/// The markdown table of rows.
std::string sweepTableMarkdown(const std::vector<SweepRow>& rows);

/// The sweep's figure (PNG at path): median tracking error and the contact trial's force std
/// against the one-way delay, one line per profile (jitter / loss / bursts) and passivity on or
/// off, per mode. Throws std::runtime_error naming the path when it cannot write.
void saveSweepPlot(const std::vector<SweepRow>& rows, const std::string& path);

}  // namespace tether
