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

/// The robot side's figures (server clock, from its first tick).
struct RobotFigures {
  std::vector<double> t, error, force, free_error, contact_error;
  ContactSpan contact;
  double t_contact = NAN, t_release = NAN, t_following = NAN, steady_from = NAN, steady_to = NAN;
  Stats free_stats, contact_err_stats, steady_force, steady_fz, impact;
  double base_z_at_contact = NAN;
  Stats base_z_push;
  // Loop timing from the logs themselves: WBC ticks, MPC policies as the WBC saw them.
  Stats wbc_period, tick_time, policy_age;
  int policies = 0;
  double mpc_rate = NAN;
};

/// The operator side's figures (its own clock).
struct OperatorFigures {
  std::vector<double> t, device_force;
  Stats haptic_period, device_steady, feedback_steady, feedback_age;
  double felt = NAN;  // the device's force over the scaled force the robot measured
};

RobotFigures robotFigures(const CsvTable& robot, const Options& o) {
  RobotFigures r;
  const std::vector<double>& t = r.t = relativeTime(robot.column("t_s"));
  const auto& mode = robot.column("mode");
  const auto &ex = robot.column("ee_x"), &ey = robot.column("ee_y"), &ez = robot.column("ee_z");
  const auto &dx = robot.column("x_d_x"), &dy = robot.column("x_d_y"), &dz = robot.column("x_d_z");
  r.error.resize(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    r.error[i] = norm3(ex[i] - dx[i], ey[i] - dy[i], ez[i] - dz[i]);
  r.force = magnitude(robot, "force_x", "force_y", "force_z");
  r.contact = findContact(t, r.force, o.contact_threshold_n);
  const ContactSpan& contact = r.contact;

  // Free motion: running (mode 0) ticks before the first contact (less a margin).
  r.t_contact = contact.found ? t[contact.first] : std::numeric_limits<double>::infinity();
  r.t_release = contact.found ? t[contact.last] : t.back();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (mode[i] != 0.0) continue;
    if (!std::isfinite(r.t_following)) r.t_following = t[i];
    if (t[i] < r.t_contact - 0.5) r.free_error.push_back(r.error[i]);
    if (contact.found && t[i] >= r.t_contact + o.settle_s && t[i] <= r.t_release - 0.5) {
      r.contact_error.push_back(r.error[i]);
    }
  }
  r.free_stats = stats(r.free_error);
  r.contact_err_stats = stats(r.contact_error);
  r.steady_from = r.t_contact + o.settle_s;
  r.steady_to = r.t_release - 0.5;
  if (contact.found && r.steady_to <= r.steady_from) {
    std::fprintf(stderr,
                 "demo_report: the contact lasted under %.1f s: no steady push to measure\n",
                 o.settle_s + 0.5);
  }
  r.steady_force = stats(window(t, r.force, r.steady_from, r.steady_to));
  r.steady_fz = stats(window(t, robot.column("force_z"), r.steady_from, r.steady_to));
  r.impact = stats(window(t, r.force, r.t_contact, r.t_contact + o.settle_s));
  // How the floating base yields to the push (zero for a fixed base).
  const auto& base_z = robot.column("base_z");
  r.base_z_at_contact = contact.found ? base_z[contact.first] : NAN;
  r.base_z_push = stats(window(t, base_z, r.t_contact, r.t_release));

  r.wbc_period = stats(periods(t));
  r.tick_time = stats(robot.column("tick_time_s"));
  const auto& age = robot.column("policy_age_s");
  double t_first_policy = NAN, t_last_policy = NAN;
  for (std::size_t i = 1; i < age.size(); ++i) {
    if (std::isfinite(age[i]) && (!std::isfinite(age[i - 1]) || age[i] < age[i - 1])) {
      ++r.policies;
      if (!std::isfinite(t_first_policy)) t_first_policy = t[i];
      t_last_policy = t[i];
    }
  }
  r.mpc_rate = r.policies > 1 ? (r.policies - 1) / (t_last_policy - t_first_policy) : NAN;
  r.policy_age = stats(std::vector<double>(age.begin(), age.end()));
  return r;
}

/// A floating base that walked (its farthest from the start beyond kWalkedFrom): how far, the
/// tracking and the MPC's policies while it moved, and whether it fell.
constexpr double kWalkedFrom = 0.2;    // m
constexpr double kMovingFrom = 0.05;   // m/s of the base, over kSpeedWindow
constexpr double kSpeedWindow = 0.25;  // s
struct WalkFigures {
  bool walked = false;
  double walked_m = 0.0, path_m = 0.0, moving_s = 0.0, top_speed = 0.0;
  Stats moving_error;
  double mpc_rate = NAN;  // new policies per second while the base moved
  double start_z = NAN, lowest_z = NAN;
  bool fell = false;  // the base below 80 % of its starting height
};

WalkFigures walkFigures(const CsvTable& robot, const RobotFigures& r) {
  WalkFigures w;
  const std::vector<double>& t = r.t;
  const auto &bx = robot.column("base_x"), &by = robot.column("base_y");
  const auto& bz = robot.column("base_z");
  const auto& age = robot.column("policy_age_s");
  w.start_z = bz.front();
  w.lowest_z = *std::min_element(bz.begin(), bz.end());
  w.fell = w.lowest_z < 0.8 * w.start_z;
  std::vector<double> errors;
  int policies = 0;
  std::size_t back = 0, last_path = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    w.walked_m = std::max(w.walked_m, std::hypot(bx[i] - bx.front(), by[i] - by.front()));
    if (t[i] - t[last_path] >= 0.1) {
      w.path_m += std::hypot(bx[i] - bx[last_path], by[i] - by[last_path]);
      last_path = i;
    }
    while (t[i] - t[back] > kSpeedWindow) ++back;
    if (i == back || t[i] - t[back] < 0.5 * kSpeedWindow) continue;
    const double speed = std::hypot(bx[i] - bx[back], by[i] - by[back]) / (t[i] - t[back]);
    w.top_speed = std::max(w.top_speed, speed);
    if (speed < kMovingFrom) continue;
    errors.push_back(r.error[i]);
    w.moving_s += t[i] - t[i - 1];
    if (std::isfinite(age[i]) && (!std::isfinite(age[i - 1]) || age[i] < age[i - 1])) ++policies;
  }
  w.walked = w.walked_m > kWalkedFrom;
  w.moving_error = stats(errors);
  w.mpc_rate = w.moving_s > 0 ? policies / w.moving_s : NAN;
  return w;
}

OperatorFigures operatorFigures(const CsvTable& op, const Options& o) {
  OperatorFigures f;
  f.t = relativeTime(op.column("t"));
  f.haptic_period = stats(periods(f.t));
  const std::vector<double> feedback = magnitude(op, "fx_w", "fy_w", "fz_w");
  f.device_force = magnitude(op, "fx_dev", "fy_dev", "fz_dev");
  const ContactSpan op_contact = findContact(f.t, feedback, o.contact_threshold_n);
  if (op_contact.found) {
    const double from = f.t[op_contact.first] + o.settle_s, to = f.t[op_contact.last] - 0.5;
    f.device_steady = stats(window(f.t, f.device_force, from, to));
    f.feedback_steady = stats(window(f.t, feedback, from, to));
  }
  // The felt fraction: the device's force over the scaled force the robot measured, as the
  // operator received it, over the same steady push.
  f.felt = f.feedback_steady.mean > 0
               ? f.device_steady.mean / (o.rendering_scale * f.feedback_steady.mean)
               : NAN;
  std::vector<double> feedback_age = op.column("feedback_age");
  std::erase_if(feedback_age, [](double a) { return a < 0.0; });
  f.feedback_age = stats(feedback_age);
  return f;
}

void printWalk(const WalkFigures& w) {
  if (!w.walked) return;
  std::printf(
      "  walking       the base went %.2f m from its start (a path of %.2f m, up to %.2f m/s); "
      "while it moved (%.1f s): |ee - x_d| median %.1f mm, p90 %.1f mm; mpc %.1f Hz of new "
      "policies; base height %.3f m at the start, lowest %.3f m: %s\n",
      w.walked_m, w.path_m, w.top_speed, w.moving_s, w.moving_error.median * 1e3,
      w.moving_error.p90 * 1e3, w.mpc_rate, w.start_z, w.lowest_z, w.fell ? "FELL" : "no fall");
}

void printReport(const Options& o, std::size_t robot_rows, std::size_t op_rows,
                 const RobotFigures& r, const OperatorFigures& f) {
  std::printf("demo_report: %s (%zu WBC ticks over %.1f s), %s (%zu haptic ticks over %.1f s)\n",
              o.robot_csv.c_str(), robot_rows, r.t.back(), o.operator_csv.c_str(), op_rows,
              f.t.back());
  std::printf(
      "  tracking      before contact |ee - x_d|: median %.1f mm, p90 %.1f mm, max %.1f mm"
      " (%zu ticks from %.1f s to %.1f s)\n",
      r.free_stats.median * 1e3, r.free_stats.p90 * 1e3, r.free_stats.max * 1e3, r.free_stats.count,
      r.t_following, std::min(r.t_contact - 0.5, r.t.back()));
  if (r.contact.found) {
    std::printf(
        "  contact       from %.2f s to %.2f s (|f| > %.1f N): %d episode(s) of 0.2 s or more"
        " (1: never lost), %d shorter; impact peak %.1f N\n",
        r.t_contact, r.t_release, o.contact_threshold_n, r.contact.episodes, r.contact.spikes,
        r.impact.max);
    std::printf(
        "  force         in contact (%.1f s to %.1f s): |f| mean %.2f N, std %.2f N, "
        "min %.2f N, max %.2f N; f_z mean %.2f N\n",
        r.steady_from, r.steady_to, r.steady_force.mean, r.steady_force.std, r.steady_force.min,
        r.steady_force.max, r.steady_fz.mean);
    std::printf(
        "                at the device: mean %.2f N, std %.3f N (%.0f %% of the %.2f x scaled "
        "measured force); |ee - x_d| in contact median %.1f mm (x_d lies inside the block)\n",
        f.device_steady.mean, f.device_steady.std, 100.0 * f.felt, o.rendering_scale,
        r.contact_err_stats.median * 1e3);
    if (r.base_z_push.max - r.base_z_push.min > 1e-6) {
      std::printf("                base height %.3f m at contact, %.3f .. %.3f m during the push\n",
                  r.base_z_at_contact, r.base_z_push.min, r.base_z_push.max);
    }
  } else {
    std::printf("  contact       none: |f| never exceeded %.1f N (max %.2f N)\n",
                o.contact_threshold_n, stats(r.force).max);
  }
  std::printf(
      "  wbc loop      %.1f Hz, period median %.0f us, std %.0f us, p99 %.0f us, max %.0f"
      " us; tick compute median %.0f us, p99 %.0f us\n",
      1.0 / r.wbc_period.mean, r.wbc_period.median * 1e6, r.wbc_period.std * 1e6,
      r.wbc_period.p99 * 1e6, r.wbc_period.max * 1e6, r.tick_time.median * 1e6,
      r.tick_time.p99 * 1e6);
  std::printf(
      "  mpc           %.1f Hz of new policies at the WBC (%d), policy age median %.1f ms,"
      " p99 %.1f ms\n",
      r.mpc_rate, r.policies, r.policy_age.median * 1e3, r.policy_age.p99 * 1e3);
  std::printf(
      "  haptic loop   %.1f Hz, period median %.0f us, std %.0f us, p99 %.0f us, max %.0f"
      " us\n",
      1.0 / f.haptic_period.mean, f.haptic_period.median * 1e6, f.haptic_period.std * 1e6,
      f.haptic_period.p99 * 1e6, f.haptic_period.max * 1e6);
  std::printf(
      "  feedback age  at the device: median %.2f ms, p99 %.2f ms (one-way latency plus"
      " the wrench period)\n",
      f.feedback_age.median * 1e3, f.feedback_age.p99 * 1e3);
}

std::string reportJson(const RobotFigures& r, const OperatorFigures& f, const WalkFigures& w) {
  JsonObject json;
  if (w.walked) {
    json.add("walked_m", w.walked_m);
    json.add("walked_path_m", w.path_m);
    json.add("walking_s", w.moving_s);
    json.addStats("walking_error_m", w.moving_error);
    json.add("walking_mpc_rate_hz", w.mpc_rate);
    json.add("walking_lowest_base_z_m", w.lowest_z);
    json.add("fell", w.fell ? 1 : 0);
  }
  json.addStats("free_motion_error_m", r.free_stats);
  json.addStats("contact_error_m", r.contact_err_stats);
  json.add("contact_time_s", r.contact.found ? r.t_contact : NAN);
  json.add("release_time_s", r.contact.found ? r.t_release : NAN);
  json.add("contact_episodes", r.contact.episodes);
  json.add("contact_spikes", r.contact.spikes);
  json.add("impact_peak_force_n", r.impact.max);
  json.addStats("steady_force_n", r.steady_force);
  json.addStats("steady_force_z_n", r.steady_fz);
  json.addStats("device_force_steady_n", f.device_steady);
  json.add("device_force_over_scaled_measured", f.felt);
  json.add("base_z_at_contact_m", r.base_z_at_contact);
  json.addStats("base_z_during_push_m", r.base_z_push);
  json.addStats("wbc_period_s", r.wbc_period);
  json.addStats("wbc_tick_time_s", r.tick_time);
  json.add("mpc_rate_hz", r.mpc_rate);
  json.addStats("policy_age_s", r.policy_age);
  json.addStats("haptic_period_s", f.haptic_period);
  json.addStats("feedback_age_s", f.feedback_age);
  return json.str();
}

void savePlots(const Options& o, const CsvTable& robot, const CsvTable& op, const RobotFigures& r,
               const OperatorFigures& f) {
  const auto out = [&](const char* name) {
    return (std::filesystem::path(o.out) / name).string();
  };
  const std::vector<double>& t = r.t;
  const std::vector<double>& t_op = f.t;
  std::vector<PlotAxes> tracking;
  const char* axis_names[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const std::string name = axis_names[a];
    tracking.push_back({"end-effector " + name + " (F_w)",
                        "t [s]",
                        name + " [m]",
                        {{"x_d (operator target)", t, robot.column("x_d_" + name)},
                         {"ee (measured)", t, robot.column("ee_" + name)}}});
  }
  tracking.push_back({"tracking error |ee - x_d|", "t [s]", "error [m]", {{"", t, r.error}}});
  savePlotPng(out("tracking.png"), tracking);

  std::vector<PlotAxes> forces;
  forces.push_back({"contact force at the robot's F/T sensor (F_w, tool weight removed)",
                    "t [s] (robot_server clock)",
                    "force [N]",
                    {{"f_x", t, robot.column("force_x")},
                     {"f_y", t, robot.column("force_y")},
                     {"f_z", t, robot.column("force_z")},
                     {"|f|", t, r.force}}});
  forces.push_back({"force rendered on the operator's hand (device frame)",
                    "t [s] (operator_station clock)",
                    "force [N]",
                    {{"f_x", t_op, op.column("fx_dev")},
                     {"f_y", t_op, op.column("fy_dev")},
                     {"f_z", t_op, op.column("fz_dev")},
                     {"|f|", t_op, f.device_force}}});
  savePlotPng(out("force.png"), forces);

  const auto& age = robot.column("policy_age_s");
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
  std::vector<double> free_mm = r.free_error, contact_mm = r.contact_error;
  for (double& v : free_mm) v *= 1e3;
  for (double& v : contact_mm) v *= 1e3;
  groups.emplace_back("before contact", free_mm);
  groups.emplace_back("steady push", contact_mm);
  saveBoxPlotPng(out("tracking_error_box.png"), "end-effector tracking error |ee - x_d|",
                 "error [mm]", groups);
}

int run(const Options& o) {
  const CsvTable robot(o.robot_csv);
  const CsvTable op(o.operator_csv);
  if (robot.rows() < 10) throw std::runtime_error(o.robot_csv + ": fewer than 10 rows");
  if (op.rows() < 10) throw std::runtime_error(o.operator_csv + ": fewer than 10 rows");
  std::filesystem::create_directories(o.out);
  const RobotFigures r = robotFigures(robot, o);
  const OperatorFigures f = operatorFigures(op, o);
  const WalkFigures w = walkFigures(robot, r);
  printReport(o, robot.rows(), op.rows(), r, f);
  printWalk(w);
  const std::string json_path = (std::filesystem::path(o.out) / "report.json").string();
  std::ofstream(json_path) << reportJson(r, f, w) << "\n";
  savePlots(o, robot, op, r, f);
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
