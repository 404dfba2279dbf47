#include "experiments/stress_sweep.hpp"

#include <fmt/format.h>

#include <cmath>

namespace tether {

std::vector<SweepCell> sweepCells(bool full) {
  std::vector<std::string> specs;
  if (full) {
    for (int delay : {0, 10, 25, 50, 100}) {
      for (int jitter : {0, 20}) {
        for (int loss : {0, 1, 5}) {
          std::string s = fmt::format("delay={}ms", delay);
          if (jitter) s += fmt::format(",jitter={}ms", jitter);
          if (loss) s += fmt::format(",loss={}%", loss);
          specs.push_back(s);
        }
      }
    }
    // Bursts: mean bad run 1 / 0.05 = 20 packets (20 ms of targets at 1 kHz), 2 % of the time.
    specs.push_back("delay=25ms,ge=0.001:0.05:0:1");
    specs.push_back("delay=50ms,ge=0.001:0.05:0:1");
  } else {
    specs = {"delay=50ms", "delay=25ms,jitter=20ms,loss=5%", "delay=10ms,ge=0.001:0.05:0:1"};
  }
  std::vector<SweepCell> cells;
  for (const std::string& s : specs) {
    SweepCell c;
    c.name = s;
    c.impairment.up = parseImpairment(s);
    c.impairment.down = c.impairment.up;
    cells.push_back(c);
  }
  if (full) {
    // The passivity layer at the longest delay (issue 10: stays stable with it on).
    SweepCell c;
    c.name = "delay=100ms + passivity";
    c.impairment.up = parseImpairment("delay=100ms");
    c.impairment.down = c.impairment.up;
    c.passivity = true;
    cells.push_back(c);
  }
  return cells;
}

SweepRow runSweepCell(const ExperimentOptions& options, const SweepCell& cell,
                      ControllerMode mode) {
  ExperimentOptions o = options;
  o.impairment = cell.impairment;
  o.passivity = cell.passivity;
  SweepRow row;
  row.cell = cell;
  row.mode = mode;
  const FreeMotionResult f = runFreeMotion(o, mode);
  row.median_error_m = f.median_error_m;
  row.p90_error_m = f.p90_error_m;
  row.fade_ticks = f.fade_ticks;
  row.rtt_median_s = f.rtt_median_s;
  row.up_loss_ratio = f.up_loss_ratio;
  const ContactTrial c = runContactTrial(o, mode, o.seed);
  row.force_std_n = c.force_std_n;
  row.peak_force_n = c.peak_force_n;
  row.holds = f.holds + c.holds;
  if (f.left_running && f.holds == 0) {
    row.tracking_stable = false;
    row.why = "free motion left running";
  } else if (!std::isfinite(f.median_error_m) || f.max_error_m > 0.5) {
    row.tracking_stable = false;
    row.why = "free motion diverged";
  }
  if (c.unstable) {
    row.contact_stable = false;
    row.why += (row.why.empty() ? "" : "; ") + std::string("contact: ") + c.why;
  }
  row.stable = row.tracking_stable && row.contact_stable;
  return row;
}

std::string sweepTableMarkdown(const std::vector<SweepRow>& rows) {
  std::string out =
      "| impairment (each way) | mode | median err (m) | p90 err (m) | RTT (ms) | up loss | force "
      "std (N) | peak (N) | holds | fade ticks | stable |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SweepRow& r : rows) {
    out += fmt::format(
        "| {} | {} | {:.4f} | {:.4f} | {:.1f} | {:.1f} % | {:.3f} | {:.1f} | {} | {} | {} |\n",
        r.cell.name, controllerModeName(r.mode), r.median_error_m, r.p90_error_m,
        r.rtt_median_s * 1e3, 100.0 * r.up_loss_ratio, r.force_std_n, r.peak_force_n, r.holds,
        r.fade_ticks, r.stable ? "yes" : "no: " + r.why);
  }
  return out;
}

}  // namespace tether
