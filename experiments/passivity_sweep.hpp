#pragma once
// The passivity table: the three contact tasks (a steady push, a tap, a slide; seeded trials that
// press and let go, by a person's arm with a varying grip) and free motion in lockstep, the
// impairment on both directions, per one-way delay (0 to 200 ms), each with and without 10 ms
// jitter and 5 % loss, for the passivity layers side by side (off, one_port at the device,
// two_port at both ends). Per cell and task: unstable trials (the contact criterion), the mean
// force std and its ratio to the same layer's undelayed value, the mean force, the transparency,
// the felt fraction (rendered over measured), the two-port drift while pressing and after release,
// and the free-motion tracking error with its ratio to the layer-off value of the same cell.
//
//   tether_experiments --sweep passivity --out DIR     (DIR/passivity.md, .json, .png, and
//                                                       DIR/passivity_forces.png)

#include <string>
#include <vector>

#include "experiments/experiments.hpp"

namespace tether {

struct PassivityCell {
  int delay_ms = 0;       // one way
  bool impaired = false;  // + 10 ms jitter and 5 % loss
  PassivityLayer layer = PassivityLayer::kOff;
  LinkImpairment impairment;    // both directions
  std::string impairment_name;  // the --impair string
};

/// full: 7 delays x 2 variants x 3 layers; short (CI): 0, 50, 200 ms plain, two-port and off.
std::vector<PassivityCell> passivityCells(bool full);
/// The cells of the given delays, variants and layers, in the full table's order.
std::vector<PassivityCell> passivityCells(const std::vector<int>& delays_ms,
                                          const std::vector<bool>& impaired,
                                          const std::vector<PassivityLayer>& layers);

/// One task of one cell.
struct PassivityRow {
  PassivityCell cell;
  ContactTask task = ContactTask::kSteadyPush;
  int trials = 0, unstable = 0;
  std::string why;  // the first unstable trial's reason
  double mean_force_std_n = 0.0, mean_force_n = 0.0, peak_force_n = 0.0;
  double transparency = 0.0;            // median of the trials' medians
  double rendered_over_measured = 0.0;  // mean over the trials
  double drift_pressing_m = 0.0;        // largest over the trials, in the scored window
  double drift_max_m = 0.0;             // largest over the trials
  double drift_after_release_m = 0.0;   // largest over the trials, 1 s after leaving the block
  int released = 0;                     // trials whose tool left the block after the task
  double free_median_error_m = 0.0;     // the cell's free motion (the same for its tasks)
  // Filled by compareRows(): force std / this layer's and task's 0 ms plain cell; free-motion
  // median error / the layer-off row of the same delay and variant (NaN when absent).
  double force_std_ratio = 0.0;
  double free_error_ratio = 0.0;
  // The first trial over time (for the plot): t since contact, measured and rendered force, drift.
  std::vector<double> trace_t, trace_measured_n, trace_rendered_n, trace_drift_mm;
};

/// Runs one cell: options.contact_trials trials of each task with release, and free motion.
std::vector<PassivityRow> runPassivityCell(const ExperimentOptions& options,
                                           const PassivityCell& cell,
                                           const std::vector<ContactTask>& tasks);
/// The ratios of every row against the rows it is compared with.
void compareRows(std::vector<PassivityRow>& rows);

std::string passivityTableMarkdown(const std::vector<PassivityRow>& rows);
std::string passivityJson(const std::vector<PassivityRow>& rows);
/// Force std and free-motion error against the delay, one line per layer and variant (PNG).
void savePassivityPlot(const std::vector<PassivityRow>& rows, const std::string& path);
/// The two-port layer's rendered and measured force and drift over time: the steady push at 0,
/// 25 and 100 ms, the tap and the slide at 25 ms (plain cells of the rows given, where present).
void savePassivityForcePlot(const std::vector<PassivityRow>& rows, const std::string& path);

}  // namespace tether
