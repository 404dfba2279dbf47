// demo_report: the figures and plots of a deploy/demo.sh run, from the CSV logs of robot_server
// (--record: one row per WBC tick) and operator_station (--record: one row per haptic tick).
//   demo_report --robot out/demo/robot.csv --operator out/demo/operator.csv --out out/demo
// Prints the report, writes it to <out>/report.json, and plots tracking.png, force.png,
// timing.png and tracking_error_box.png into <out>.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/plot/plot.hpp"

namespace tether {
namespace {

/// A numeric CSV with a header line; columns by name.
class CsvTable {
 public:
  explicit CsvTable(const std::string& path) : path_(path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error(path + ": empty (no header line)");
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) {
      index_[name] = columns_.size();
      columns_.emplace_back();
    }
    std::size_t line_number = 1;
    while (std::getline(in, line)) {
      ++line_number;
      if (line.empty()) continue;
      const char* p = line.c_str();
      for (std::size_t c = 0; c < columns_.size(); ++c) {
        char* end = nullptr;
        const double v = std::strtod(p, &end);
        if (end == p) {
          // A torn last line (the writer was stopped mid-row) ends the table.
          if (in.peek() == EOF) return;
          throw std::runtime_error(path + ":" + std::to_string(line_number) + ": column " +
                                   std::to_string(c + 1) + " is not a number");
        }
        columns_[c].push_back(v);
        p = end;
        if (*p == ',') ++p;
      }
    }
  }

  const std::vector<double>& column(const std::string& name) const {
    const auto it = index_.find(name);
    if (it == index_.end()) throw std::runtime_error(path_ + ": no column '" + name + "'");
    return columns_[it->second];
  }
  std::size_t rows() const { return columns_.empty() ? 0 : columns_.front().size(); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<double>> columns_;
};

struct Stats {
  std::size_t count = 0;
  double mean = NAN, std = NAN, min = NAN, max = NAN, median = NAN, p90 = NAN, p99 = NAN;
};

double quantileSorted(const std::vector<double>& sorted, double p) {
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  const std::size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

Stats stats(std::vector<double> v) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  Stats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double sq = 0.0;
  for (double x : v) sq += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(sq / static_cast<double>(v.size()));
  s.min = v.front();
  s.max = v.back();
  s.median = quantileSorted(v, 0.5);
  s.p90 = quantileSorted(v, 0.9);
  s.p99 = quantileSorted(v, 0.99);
  return s;
}

double norm3(double x, double y, double z) {
  return std::sqrt(x * x + y * y + z * z);
}

std::vector<double> magnitude(const CsvTable& t, const std::string& x, const std::string& y,
                              const std::string& z) {
  const auto &a = t.column(x), &b = t.column(y), &c = t.column(z);
  std::vector<double> m(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) m[i] = norm3(a[i], b[i], c[i]);
  return m;
}

std::vector<double> relativeTime(const std::vector<double>& t) {
  std::vector<double> r(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) r[i] = t[i] - t.front();
  return r;
}

std::vector<double> periods(const std::vector<double>& t) {
  std::vector<double> p;
  for (std::size_t i = 1; i < t.size(); ++i) p.push_back(t[i] - t[i - 1]);
  return p;
}

/// Contact episodes: runs where |f| stays above half the threshold and exceeds the threshold
/// somewhere. The contact spans from the first episode of at least min_duration_s to the last
/// (`first` and `last` are row indices); one episode means the contact was never lost.
struct ContactSpan {
  bool found = false;
  std::size_t first = 0, last = 0;
  int episodes = 0;  // episodes of at least min_duration_s
  int spikes = 0;    // shorter ones (impacts, bounces, disturbances)
};

ContactSpan findContact(const std::vector<double>& t, const std::vector<double>& force,
                        double threshold, double min_duration_s = 0.2) {
  ContactSpan span;
  std::size_t i = 0;
  while (i < force.size()) {
    if (!(force[i] > 0.5 * threshold)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    bool strong = false;
    while (j + 1 < force.size() && force[j + 1] > 0.5 * threshold) {
      strong = strong || force[j] > threshold;
      ++j;
    }
    strong = strong || force[j] > threshold;
    if (strong) {
      if (t[j] - t[i] >= min_duration_s) {
        ++span.episodes;
        if (!span.found) span.first = i;
        span.found = true;
        span.last = j;
      } else {
        ++span.spikes;
      }
    }
    i = j + 1;
  }
  return span;
}

/// Values of v whose time lies in [from, to].
std::vector<double> window(const std::vector<double>& t, const std::vector<double>& v, double from,
                           double to) {
  std::vector<double> out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= from && t[i] <= to) out.push_back(v[i]);
  }
  return out;
}

struct Options {
  std::string robot_csv = "out/demo/robot.csv";
  std::string operator_csv = "out/demo/operator.csv";
  std::string out = "out/demo";
  double contact_threshold_n = 3.0;
  double settle_s = 1.0;
  double rendering_scale = 0.15;  // device newtons per robot newton (operator.yaml rendering.scale)
};

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

class JsonObject {
 public:
  void add(const std::string& key, double v) {
    items_.push_back("\"" + key + "\": " + jsonNumber(v));
  }
  void addStats(const std::string& key, const Stats& s, double scale = 1.0) {
    JsonObject o;
    o.add("count", static_cast<double>(s.count));
    o.add("mean", s.mean * scale);
    o.add("std", s.std * scale);
    o.add("min", s.min * scale);
    o.add("median", s.median * scale);
    o.add("p90", s.p90 * scale);
    o.add("p99", s.p99 * scale);
    o.add("max", s.max * scale);
    addObject(key, o);
  }
  void addObject(const std::string& key, const JsonObject& o) {
    items_.push_back("\"" + key + "\": " + o.str());
  }
  std::string str() const {
    std::string s = "{";
    for (std::size_t i = 0; i < items_.size(); ++i) s += (i ? ", " : "") + items_[i];
    return s + "}";
  }

 private:
  std::vector<std::string> items_;
};

int run(const Options& o) {
  const CsvTable robot(o.robot_csv);
  const CsvTable op(o.operator_csv);
  if (robot.rows() < 10) throw std::runtime_error(o.robot_csv + ": fewer than 10 rows");
  if (op.rows() < 10) throw std::runtime_error(o.operator_csv + ": fewer than 10 rows");
  std::filesystem::create_directories(o.out);

  // Robot side (server clock, from its first tick).
  const std::vector<double> t = relativeTime(robot.column("t_s"));
  const auto& mode = robot.column("mode");
  const auto &ex = robot.column("ee_x"), &ey = robot.column("ee_y"), &ez = robot.column("ee_z");
  const auto &dx = robot.column("x_d_x"), &dy = robot.column("x_d_y"), &dz = robot.column("x_d_z");
  std::vector<double> error(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    error[i] = norm3(ex[i] - dx[i], ey[i] - dy[i], ez[i] - dz[i]);
  const std::vector<double> force = magnitude(robot, "force_x", "force_y", "force_z");
  const ContactSpan contact = findContact(t, force, o.contact_threshold_n);

  // Free motion: running (mode 0) ticks before the first contact (less a margin).
  const double t_contact =
      contact.found ? t[contact.first] : std::numeric_limits<double>::infinity();
  const double t_release = contact.found ? t[contact.last] : t.back();
  std::vector<double> free_error, contact_error;
  double t_following = NAN;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (mode[i] != 0.0) continue;
    if (!std::isfinite(t_following)) t_following = t[i];
    if (t[i] < t_contact - 0.5) free_error.push_back(error[i]);
    if (contact.found && t[i] >= t_contact + o.settle_s && t[i] <= t_release - 0.5) {
      contact_error.push_back(error[i]);
    }
  }
  const Stats free_stats = stats(free_error);
  const Stats contact_err_stats = stats(contact_error);
  const double steady_from = t_contact + o.settle_s, steady_to = t_release - 0.5;
  if (contact.found && steady_to <= steady_from) {
    std::fprintf(stderr,
                 "demo_report: the contact lasted under %.1f s: no steady push to measure\n",
                 o.settle_s + 0.5);
  }
  const Stats steady_force = stats(window(t, force, steady_from, steady_to));
  const Stats steady_fz = stats(window(t, robot.column("force_z"), steady_from, steady_to));
  const Stats impact = stats(window(t, force, t_contact, t_contact + o.settle_s));
  // How the floating base yields to the push (zero for a fixed base).
  const auto& base_z = robot.column("base_z");
  const double base_z_at_contact = contact.found ? base_z[contact.first] : NAN;
  const Stats base_z_push = stats(window(t, base_z, t_contact, t_release));

  // Loop timing from the logs themselves: WBC ticks, MPC policies as the WBC saw them.
  const Stats wbc_period = stats(periods(t));
  const Stats tick_time = stats(robot.column("tick_time_s"));
  const auto& age = robot.column("policy_age_s");
  int policies = 0;
  double t_first_policy = NAN, t_last_policy = NAN;
  for (std::size_t i = 1; i < age.size(); ++i) {
    if (std::isfinite(age[i]) && (!std::isfinite(age[i - 1]) || age[i] < age[i - 1])) {
      ++policies;
      if (!std::isfinite(t_first_policy)) t_first_policy = t[i];
      t_last_policy = t[i];
    }
  }
  const double mpc_rate = policies > 1 ? (policies - 1) / (t_last_policy - t_first_policy) : NAN;
  const Stats policy_age = stats(std::vector<double>(age.begin(), age.end()));

  // Operator side (its own clock).
  const std::vector<double> t_op = relativeTime(op.column("t"));
  const Stats haptic_period = stats(periods(t_op));
  const std::vector<double> feedback = magnitude(op, "fx_w", "fy_w", "fz_w");
  const std::vector<double> device_force = magnitude(op, "fx_dev", "fy_dev", "fz_dev");
  const ContactSpan op_contact = findContact(t_op, feedback, o.contact_threshold_n);
  Stats device_steady, feedback_steady;
  if (op_contact.found) {
    const double from = t_op[op_contact.first] + o.settle_s, to = t_op[op_contact.last] - 0.5;
    device_steady = stats(window(t_op, device_force, from, to));
    feedback_steady = stats(window(t_op, feedback, from, to));
  }
  // The felt fraction: the device's force over the scaled force the robot measured, as the
  // operator received it, over the same steady push.
  const double felt = feedback_steady.mean > 0
                          ? device_steady.mean / (o.rendering_scale * feedback_steady.mean)
                          : NAN;
  std::vector<double> feedback_age = op.column("feedback_age");
  std::erase_if(feedback_age, [](double a) { return a < 0.0; });
  const Stats feedback_age_stats = stats(feedback_age);

  // The report.
  std::printf("demo_report: %s (%zu WBC ticks over %.1f s), %s (%zu haptic ticks over %.1f s)\n",
              o.robot_csv.c_str(), robot.rows(), t.back(), o.operator_csv.c_str(), op.rows(),
              t_op.back());
  std::printf(
      "  tracking      before contact |ee - x_d|: median %.1f mm, p90 %.1f mm, max %.1f mm"
      " (%zu ticks from %.1f s to %.1f s)\n",
      free_stats.median * 1e3, free_stats.p90 * 1e3, free_stats.max * 1e3, free_stats.count,
      t_following, std::min(t_contact - 0.5, t.back()));
  if (contact.found) {
    std::printf(
        "  contact       from %.2f s to %.2f s (|f| > %.1f N): %d episode(s) of 0.2 s or more"
        " (1: never lost), %d shorter; impact peak %.1f N\n",
        t_contact, t_release, o.contact_threshold_n, contact.episodes, contact.spikes, impact.max);
    std::printf(
        "  force         in contact (%.1f s to %.1f s): |f| mean %.2f N, std %.2f N, "
        "min %.2f N, max %.2f N; f_z mean %.2f N\n",
        steady_from, steady_to, steady_force.mean, steady_force.std, steady_force.min,
        steady_force.max, steady_fz.mean);
    std::printf(
        "                at the device: mean %.2f N, std %.3f N (%.0f %% of the %.2f x scaled "
        "measured force); |ee - x_d| in contact median %.1f mm (x_d lies inside the block)\n",
        device_steady.mean, device_steady.std, 100.0 * felt, o.rendering_scale,
        contact_err_stats.median * 1e3);
    if (base_z_push.max - base_z_push.min > 1e-6) {
      std::printf("                base height %.3f m at contact, %.3f .. %.3f m during the push\n",
                  base_z_at_contact, base_z_push.min, base_z_push.max);
    }
  } else {
    std::printf("  contact       none: |f| never exceeded %.1f N (max %.2f N)\n",
                o.contact_threshold_n, stats(force).max);
  }
  std::printf(
      "  wbc loop      %.1f Hz, period median %.0f us, std %.0f us, p99 %.0f us, max %.0f"
      " us; tick compute median %.0f us, p99 %.0f us\n",
      1.0 / wbc_period.mean, wbc_period.median * 1e6, wbc_period.std * 1e6, wbc_period.p99 * 1e6,
      wbc_period.max * 1e6, tick_time.median * 1e6, tick_time.p99 * 1e6);
  std::printf(
      "  mpc           %.1f Hz of new policies at the WBC (%d), policy age median %.1f ms,"
      " p99 %.1f ms\n",
      mpc_rate, policies, policy_age.median * 1e3, policy_age.p99 * 1e3);
  std::printf(
      "  haptic loop   %.1f Hz, period median %.0f us, std %.0f us, p99 %.0f us, max %.0f"
      " us\n",
      1.0 / haptic_period.mean, haptic_period.median * 1e6, haptic_period.std * 1e6,
      haptic_period.p99 * 1e6, haptic_period.max * 1e6);
  std::printf(
      "  feedback age  at the device: median %.2f ms, p99 %.2f ms (one-way latency plus"
      " the wrench period)\n",
      feedback_age_stats.median * 1e3, feedback_age_stats.p99 * 1e3);

  JsonObject json;
  json.addStats("free_motion_error_m", free_stats);
  json.addStats("contact_error_m", contact_err_stats);
  json.add("contact_time_s", contact.found ? t_contact : NAN);
  json.add("release_time_s", contact.found ? t_release : NAN);
  json.add("contact_episodes", contact.episodes);
  json.add("contact_spikes", contact.spikes);
  json.add("impact_peak_force_n", impact.max);
  json.addStats("steady_force_n", steady_force);
  json.addStats("steady_force_z_n", steady_fz);
  json.addStats("device_force_steady_n", device_steady);
  json.add("device_force_over_scaled_measured", felt);
  json.add("base_z_at_contact_m", base_z_at_contact);
  json.addStats("base_z_during_push_m", base_z_push);
  json.addStats("wbc_period_s", wbc_period);
  json.addStats("wbc_tick_time_s", tick_time);
  json.add("mpc_rate_hz", mpc_rate);
  json.addStats("policy_age_s", policy_age);
  json.addStats("haptic_period_s", haptic_period);
  json.addStats("feedback_age_s", feedback_age_stats);
  const std::string json_path = (std::filesystem::path(o.out) / "report.json").string();
  std::ofstream(json_path) << json.str() << "\n";

  // The plots.
  const auto out = [&](const char* name) {
    return (std::filesystem::path(o.out) / name).string();
  };
  std::vector<PlotAxes> tracking;
  const char* axis_names[] = {"x", "y", "z"};
  const std::vector<double>* ee[] = {&ex, &ey, &ez};
  const std::vector<double>* xd[] = {&dx, &dy, &dz};
  for (int a = 0; a < 3; ++a) {
    tracking.push_back({std::string("end-effector ") + axis_names[a] + " (F_w)",
                        "t [s]",
                        std::string(axis_names[a]) + " [m]",
                        {{"x_d (operator target)", t, *xd[a]}, {"ee (measured)", t, *ee[a]}}});
  }
  tracking.push_back({"tracking error |ee - x_d|", "t [s]", "error [m]", {{"", t, error}}});
  savePlotPng(out("tracking.png"), tracking);

  std::vector<PlotAxes> forces;
  forces.push_back({"contact force at the robot's F/T sensor (F_w, tool weight removed)",
                    "t [s] (robot_server clock)",
                    "force [N]",
                    {{"f_x", t, robot.column("force_x")},
                     {"f_y", t, robot.column("force_y")},
                     {"f_z", t, robot.column("force_z")},
                     {"|f|", t, force}}});
  forces.push_back({"force rendered on the operator's hand (device frame)",
                    "t [s] (operator_station clock)",
                    "force [N]",
                    {{"f_x", t_op, op.column("fx_dev")},
                     {"f_y", t_op, op.column("fy_dev")},
                     {"f_z", t_op, op.column("fz_dev")},
                     {"|f|", t_op, device_force}}});
  savePlotPng(out("force.png"), forces);

  std::vector<PlotAxes> timing;
  std::vector<double> wbc_ms = periods(t), op_ms = periods(t_op), age_ms(age.begin(), age.end());
  for (double& v : wbc_ms) v *= 1e3;
  for (double& v : op_ms) v *= 1e3;
  for (double& v : age_ms) v *= 1e3;
  timing.push_back({"WBC tick period (400 Hz: 2.5 ms)",
                    "t [s]",
                    "period [ms]",
                    {{"", std::vector<double>(t.begin() + 1, t.end()), wbc_ms}}});
  timing.push_back({"MPC policy age at the WBC", "t [s]", "age [ms]", {{"", t, age_ms}}});
  timing.push_back({"haptic loop period (1 kHz: 1 ms)",
                    "t [s]",
                    "period [ms]",
                    {{"", std::vector<double>(t_op.begin() + 1, t_op.end()), op_ms}}});
  savePlotPng(out("timing.png"), timing, 1200, 260);

  std::vector<std::pair<std::string, std::vector<double>>> groups;
  std::vector<double> free_mm = free_error, contact_mm = contact_error;
  for (double& v : free_mm) v *= 1e3;
  for (double& v : contact_mm) v *= 1e3;
  groups.emplace_back("before contact", free_mm);
  groups.emplace_back("steady push", contact_mm);
  saveBoxPlotPng(out("tracking_error_box.png"), "end-effector tracking error |ee - x_d|",
                 "error [mm]", groups);
  std::printf(
      "  written       %s, tracking.png, force.png, timing.png, tracking_error_box.png"
      " in %s\n",
      json_path.c_str(), o.out.c_str());
  return 0;
}

}  // namespace
}  // namespace tether

int main(int argc, char** argv) {
  tether::Options o;
  CLI::App app{"demo_report: figures and plots of a deploy/demo.sh run from its CSV logs"};
  app.add_option("--robot", o.robot_csv, "robot_server --record CSV")->capture_default_str();
  app.add_option("--operator", o.operator_csv, "operator_station --record CSV")
      ->capture_default_str();
  app.add_option("--out", o.out, "folder for report.json and the PNG plots")->capture_default_str();
  app.add_option("--contact-threshold", o.contact_threshold_n, "N: |f| above this is contact")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--settle", o.settle_s, "s after first contact before the steady push is measured")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--rendering-scale", o.rendering_scale,
                 "device N per robot N (operator.yaml rendering.scale), for the felt fraction")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return tether::run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "demo_report: %s\n", e.what());
    return 1;
  }
}
