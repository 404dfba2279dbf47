#include "experiments/stress_sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "common/plot/plot.hpp"

namespace tether {

namespace {

SweepCell makeCell(int delay_ms, int jitter_ms, int loss_pct, const std::string& burst,
                   PassivityLayer passivity = PassivityLayer::kOff) {
  SweepCell c;
  c.name = fmt::format("delay={}ms", delay_ms);
  if (jitter_ms) c.name += fmt::format(",jitter={}ms", jitter_ms);
  if (loss_pct) c.name += fmt::format(",loss={}%", loss_pct);
  if (!burst.empty()) c.name += ",ge=" + burst;
  c.impairment.up = parseImpairment(c.name);
  c.impairment.down = c.impairment.up;
  c.delay_s = 1e-3 * delay_ms;
  c.passivity = passivity;
  if (!burst.empty()) {
    c.profile = "Gilbert-Elliott bursts";
  } else {
    c.profile = jitter_ms ? fmt::format("jitter {} ms", jitter_ms) : std::string("no jitter");
    c.profile += loss_pct ? fmt::format(", loss {} %", loss_pct) : std::string(", no loss");
  }
  if (passivity == PassivityLayer::kOnePort) {
    c.name += " + passivity";
    c.profile += ", passivity on";
  } else if (passivity == PassivityLayer::kTwoPort) {
    c.name += " + two-port";
    c.profile += ", two-port";
  }
  return c;
}

}  // namespace

std::vector<SweepCell> sweepCells(bool full) {
  // Bursts: mean bad run 1 / 0.05 = 20 packets (20 ms of targets at 1 kHz), 2 % of the time.
  const std::string burst = "0.001:0.05:0:1";
  std::vector<SweepCell> cells;
  if (full) {
    for (int delay : {0, 10, 25, 50, 100}) {
      for (int jitter : {0, 20}) {
        for (int loss : {0, 1, 5}) cells.push_back(makeCell(delay, jitter, loss, ""));
      }
    }
    cells.push_back(makeCell(25, 0, 0, burst));
    cells.push_back(makeCell(50, 0, 0, burst));
    // The one-port layer on every delay (the contact stays stable at 100 ms with it).
    for (int delay : {0, 10, 25, 50, 100}) {
      cells.push_back(makeCell(delay, 0, 0, "", PassivityLayer::kOnePort));
    }
    // And the two-port layer (stable at every delay, drift compensated).
    for (int delay : {0, 10, 25, 50, 100}) {
      cells.push_back(makeCell(delay, 0, 0, "", PassivityLayer::kTwoPort));
    }
  } else {
    cells = {makeCell(50, 0, 0, ""), makeCell(25, 20, 5, ""), makeCell(10, 0, 0, burst),
             makeCell(100, 0, 0, "", PassivityLayer::kOnePort),
             makeCell(100, 0, 0, "", PassivityLayer::kTwoPort)};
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
  row.contact_losses = c.contact_losses;
  row.min_passivity_energy_j = c.min_passivity_energy_j;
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
      "std (N) | peak (N) | separations | holds | fade ticks | stable |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SweepRow& r : rows) {
    out += fmt::format(
        "| {} | {} | {:.4f} | {:.4f} | {:.1f} | {:.1f} % | {:.3f} | {:.1f} | {} | {} | {} | {} "
        "|\n",
        r.cell.name, controllerModeName(r.mode), r.median_error_m, r.p90_error_m,
        r.rtt_median_s * 1e3, 100.0 * r.up_loss_ratio, r.force_std_n, r.peak_force_n,
        r.contact_losses, r.holds, r.fade_ticks, r.stable ? "yes" : "no: " + r.why);
  }
  return out;
}

void saveSweepPlot(const std::vector<SweepRow>& rows, const std::string& path) {
  // One line per (profile, mode), in the order the cells come; x: one-way delay (ms).
  std::vector<std::string> order;
  std::map<std::string, std::pair<PlotSeries, PlotSeries>> lines;
  const bool one_mode = std::all_of(rows.begin(), rows.end(),
                                    [&](const SweepRow& r) { return r.mode == rows.front().mode; });
  for (const SweepRow& r : rows) {
    const std::string label =
        one_mode ? r.cell.profile : r.cell.profile + " (" + controllerModeName(r.mode) + ")";
    auto [it, inserted] = lines.try_emplace(label);
    if (inserted) {
      order.push_back(label);
      it->second.first.label = it->second.second.label = label;
    }
    it->second.first.x.push_back(1e3 * r.cell.delay_s);
    it->second.first.y.push_back(1e3 * r.median_error_m);
    it->second.second.x.push_back(1e3 * r.cell.delay_s);
    it->second.second.y.push_back(r.force_std_n);
  }
  PlotAxes tracking{"free motion: median tracking error vs one-way delay",
                    "one-way delay (ms)",
                    "median error (mm)",
                    {}};
  PlotAxes force{"contact: force std over [0.1, 1.6] s after contact vs one-way delay",
                 "one-way delay (ms)",
                 "force std (N)",
                 {}};
  for (const std::string& label : order) {
    tracking.series.push_back(lines[label].first);
    force.series.push_back(lines[label].second);
  }
  savePlotPng(path, {tracking, force}, 1200, 420);
}

}  // namespace tether
