#include "experiments/passivity_sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "common/plot/plot.hpp"

namespace tether {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

PassivityCell makeCell(int delay_ms, bool impaired, PassivityLayer layer) {
  PassivityCell c;
  c.delay_ms = delay_ms;
  c.impaired = impaired;
  c.layer = layer;
  c.impairment_name = fmt::format("delay={}ms", delay_ms);
  if (impaired) c.impairment_name += ",jitter=10ms,loss=5%";
  c.impairment.up = parseImpairment(c.impairment_name);
  c.impairment.down = c.impairment.up;
  c.impairment.down.seed = c.impairment.up.seed + 1;
  return c;
}

std::string variantName(const PassivityCell& c) {
  return c.impaired ? "jitter 10 ms, loss 5 %" : "delay only";
}

std::string num(double v, const char* format) {
  return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : std::string("-");
}

}  // namespace

std::vector<PassivityCell> passivityCells(const std::vector<int>& delays_ms,
                                          const std::vector<bool>& impaired,
                                          const std::vector<PassivityLayer>& layers) {
  std::vector<PassivityCell> cells;
  for (bool variant : impaired) {
    for (int delay : delays_ms) {
      for (PassivityLayer layer : layers) cells.push_back(makeCell(delay, variant, layer));
    }
  }
  return cells;
}

std::vector<PassivityCell> passivityCells(bool full) {
  if (!full) {
    return passivityCells({0, 50, 200}, {false}, {PassivityLayer::kOff, PassivityLayer::kTwoPort});
  }
  return passivityCells({0, 5, 10, 25, 50, 100, 200}, {false, true},
                        {PassivityLayer::kOff, PassivityLayer::kOnePort, PassivityLayer::kTwoPort});
}

namespace {

PassivityRow taskRow(const ExperimentOptions& o, const PassivityCell& cell, ContactTask task) {
  ExperimentOptions to = o;
  to.contact_task = task;
  PassivityRow row;
  row.cell = cell;
  row.task = task;
  const ContactResult contact = runContact(to, ControllerMode::kAugmented);
  std::vector<double> transparency;
  double force_sum = 0.0, felt_sum = 0.0;
  int felt_n = 0;
  for (const ContactTrial& t : contact.trials) {
    ++row.trials;
    if (t.unstable) {
      ++row.unstable;
      if (row.why.empty()) row.why = t.why;
    }
    force_sum += t.mean_force_n;
    if (std::isfinite(t.transparency)) transparency.push_back(t.transparency);
    if (std::isfinite(t.rendered_over_measured)) {
      felt_sum += t.rendered_over_measured;
      ++felt_n;
    }
    row.drift_max_m = std::max(row.drift_max_m, t.drift_max_m);
    row.drift_pressing_m = std::max(row.drift_pressing_m, t.drift_pressing_m);
    if (t.released) {
      ++row.released;
      row.drift_after_release_m = std::max(row.drift_after_release_m, t.drift_after_release_m);
    }
  }
  if (!contact.trials.empty()) {
    const ContactTrial& first = contact.trials.front();
    for (std::size_t i = 0; i < first.t.size(); ++i) {
      row.trace_t.push_back(first.t[i] - first.t_contact);
      row.trace_measured_n.push_back(first.force_n[i]);
      row.trace_rendered_n.push_back(first.rendered_n[i]);
      row.trace_drift_mm.push_back(1e3 * first.drift_m[i]);
    }
  }
  row.mean_force_std_n = contact.mean_force_std_n;
  row.mean_force_n = row.trials ? force_sum / row.trials : kNaN;
  row.peak_force_n = contact.peak_force_n;
  row.transparency = quantile(transparency, 0.5);
  row.rendered_over_measured = felt_n ? felt_sum / felt_n : kNaN;
  if (row.released == 0) row.drift_after_release_m = kNaN;
  return row;
}

}  // namespace

std::vector<PassivityRow> runPassivityCell(const ExperimentOptions& options,
                                           const PassivityCell& cell,
                                           const std::vector<ContactTask>& tasks) {
  ExperimentOptions o = options;
  o.impairment = cell.impairment;
  o.passivity = cell.layer;
  o.contact_push = ContactPush::kIntoSurface;
  o.contact_release = true;
  o.human_arm = true;
  std::vector<PassivityRow> rows;
  for (ContactTask task : tasks) rows.push_back(taskRow(o, cell, task));
  const double free = runFreeMotion(o, ControllerMode::kAugmented).median_error_m;
  for (PassivityRow& r : rows) r.free_median_error_m = free;
  return rows;
}

void compareRows(std::vector<PassivityRow>& rows) {
  std::map<std::pair<PassivityLayer, ContactTask>, double> undelayed;
  std::map<std::pair<int, bool>, double> off_error;
  for (const PassivityRow& r : rows) {
    if (r.cell.delay_ms == 0 && !r.cell.impaired) {
      undelayed[{r.cell.layer, r.task}] = r.mean_force_std_n;
    }
    if (r.cell.layer == PassivityLayer::kOff) {
      off_error[{r.cell.delay_ms, r.cell.impaired}] = r.free_median_error_m;
    }
  }
  for (PassivityRow& r : rows) {
    const auto u = undelayed.find({r.cell.layer, r.task});
    r.force_std_ratio =
        u != undelayed.end() && u->second > 0 ? r.mean_force_std_n / u->second : kNaN;
    const auto e = off_error.find({r.cell.delay_ms, r.cell.impaired});
    r.free_error_ratio =
        e != off_error.end() && e->second > 0 ? r.free_median_error_m / e->second : kNaN;
  }
}

std::string passivityTableMarkdown(const std::vector<PassivityRow>& rows) {
  std::string out =
      "| one-way delay | jitter, loss | layer | task | unstable | force std (N) | / undelayed | "
      "mean force (N) | peak (N) | transparency | rendered / measured | drift pressing (mm) | "
      "drift 1 s after release (mm) | free-motion median err (mm) | / layer off |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const PassivityRow& r : rows) {
    out += fmt::format(
        "| {} ms | {} | {} | {} | {}/{}{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
        r.cell.delay_ms, r.cell.impaired ? "10 ms, 5 %" : "-", toString(r.cell.layer),
        toString(r.task), r.unstable, r.trials, r.why.empty() ? "" : " (" + r.why + ")",
        num(r.mean_force_std_n, "{:.2f}"), num(r.force_std_ratio, "{:.2f}"),
        num(r.mean_force_n, "{:.1f}"), num(r.peak_force_n, "{:.0f}"), num(r.transparency, "{:.2f}"),
        num(r.rendered_over_measured, "{:.2f}"), num(1e3 * r.drift_pressing_m, "{:.1f}"),
        num(1e3 * r.drift_after_release_m, "{:.3f}"), num(1e3 * r.free_median_error_m, "{:.2f}"),
        num(r.free_error_ratio, "{:.3f}"));
  }
  return out;
}

std::string passivityJson(const std::vector<PassivityRow>& rows) {
  auto j = [](double v) {
    return std::isfinite(v) ? fmt::format("{}", v) : std::string("null");
  };
  std::string out = "{\"rows\": [";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const PassivityRow& r = rows[i];
    out += fmt::format(
        "{}{{\"delay_ms\": {}, \"impaired\": {}, \"impairment\": \"{}\", \"layer\": \"{}\", "
        "\"task\": \"{}\", \"trials\": {}, \"unstable\": {}, \"why\": \"{}\", "
        "\"mean_force_std_n\": {}, \"force_std_ratio\": {}, \"mean_force_n\": {}, "
        "\"peak_force_n\": {}, \"transparency\": {}, \"rendered_over_measured\": {}, "
        "\"drift_pressing_m\": {}, \"drift_max_m\": {}, \"drift_after_release_m\": {}, "
        "\"released\": {}, \"free_median_error_m\": {}, \"free_error_ratio\": {}}}",
        i ? ", " : "", r.cell.delay_ms, r.cell.impaired ? "true" : "false", r.cell.impairment_name,
        toString(r.cell.layer), toString(r.task), r.trials, r.unstable, r.why,
        j(r.mean_force_std_n), j(r.force_std_ratio), j(r.mean_force_n), j(r.peak_force_n),
        j(r.transparency), j(r.rendered_over_measured), j(r.drift_pressing_m), j(r.drift_max_m),
        j(r.drift_after_release_m), r.released, j(r.free_median_error_m), j(r.free_error_ratio));
  }
  return out + "]}\n";
}

void savePassivityPlot(const std::vector<PassivityRow>& rows, const std::string& path) {
  std::vector<std::string> order;
  std::map<std::string, std::pair<PlotSeries, PlotSeries>> lines;
  for (const PassivityRow& r : rows) {
    if (r.task != ContactTask::kSteadyPush) continue;
    const std::string label = std::string(toString(r.cell.layer)) + ", " + variantName(r.cell);
    auto [it, inserted] = lines.try_emplace(label);
    if (inserted) {
      order.push_back(label);
      it->second.first.label = it->second.second.label = label;
    }
    it->second.first.x.push_back(r.cell.delay_ms);
    it->second.first.y.push_back(r.mean_force_std_n);
    it->second.second.x.push_back(r.cell.delay_ms);
    it->second.second.y.push_back(1e3 * r.free_median_error_m);
  }
  PlotAxes force{"steady push: mean force std over [0.1, 1.6] s after contact vs one-way delay",
                 "one-way delay (ms)",
                 "force std (N)",
                 {}};
  PlotAxes tracking{"free motion: median tracking error vs one-way delay",
                    "one-way delay (ms)",
                    "median error (mm)",
                    {}};
  for (const std::string& label : order) {
    force.series.push_back(lines[label].first);
    tracking.series.push_back(lines[label].second);
  }
  savePlotPng(path, {force, tracking}, 1200, 420);
}

void savePassivityForcePlot(const std::vector<PassivityRow>& rows, const std::string& path) {
  // The two-port layer's first trial: the steady push at 0, 25 and 100 ms, the tap and the slide
  // at 25 ms (plain cells, where present).
  const std::vector<std::pair<ContactTask, int>> panels = {
      {ContactTask::kSteadyPush, 0},   {ContactTask::kSteadyPush, 25},
      {ContactTask::kSteadyPush, 100}, {ContactTask::kTap, 25},
      {ContactTask::kSlide, 25},       {ContactTask::kSlide, 100}};
  std::vector<PlotAxes> axes;
  for (const auto& [task, delay] : panels) {
    for (const PassivityRow& r : rows) {
      if (r.task != task || r.cell.impaired || r.cell.delay_ms != delay ||
          r.cell.layer != PassivityLayer::kTwoPort) {
        continue;
      }
      axes.push_back(
          {fmt::format("two_port, {} at {} ms one way (first trial)", toString(task), delay),
           "time since contact (s)",
           "force (N, robot); drift (mm)",
           {{"measured", r.trace_t, r.trace_measured_n},
            {"rendered (device / scale)", r.trace_t, r.trace_rendered_n},
            {"drift (mm)", r.trace_t, r.trace_drift_mm}}});
    }
  }
  if (!axes.empty()) savePlotPng(path, axes, 1200, 300);
}

}  // namespace tether
