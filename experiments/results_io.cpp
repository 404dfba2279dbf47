#include "experiments/results_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "common/plot/plot.hpp"
#include "experiments/results_mcap.hpp"

namespace tether {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.6g}", v);
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string settingsJson(const ExperimentOptions& o) {
  std::string modes;
  for (ControllerMode m : o.modes)
    modes += (modes.empty() ? "" : ", ") + quoted(controllerModeName(m));
  return fmt::format(
      "{{\"modes\": [{}], \"robot\": \"quadruped_manipulator\", \"lockstep\": true, "
      "\"mpc_latency_s\": {}, \"wbc_rate_hz\": 400, \"haptic_rate_hz\": 1000, "
      "\"physics_rate_hz\": 1000, \"seed\": {}, \"free_motion_s\": {}, \"warmup_s\": {}, "
      "\"free_motion_trajectory\": {}, \"free_motion_amplitude_m\": {}, "
      "\"free_motion_bandwidth_hz\": {}, \"contact_trials\": {}, \"contact_window_s\": [0.1, 1.6], "
      "\"contact_push\": {}, \"contact_approach_speed_m_s\": {}, \"passivity\": {}, \"impair_up\": "
      "{}, \"impair_down\": {}, "
      "\"robot_config\": {}, \"sim_config\": {}, \"operator_config\": {}}}",
      modes, num(o.mpc_latency_s), o.seed, num(o.free_motion_s), num(o.warmup_s),
      quoted(o.trajectory_csv.empty() ? "smooth_random" : o.trajectory_csv),
      num(o.free_motion_amplitude_m), num(o.free_motion_bandwidth_hz), o.contact_trials,
      quoted(toString(o.contact_push)), num(o.contact_approach_speed_m_s),
      quoted(toString(o.passivity)), quoted(o.impairment.up.describe()),
      quoted(o.impairment.down.describe()),
      quoted(o.robot_config.empty() ? "deploy/robot.yaml" : o.robot_config),
      quoted(o.sim_config.empty() ? "deploy/sim.yaml" : o.sim_config),
      quoted(o.operator_config.empty() ? "deploy/operator.yaml" : o.operator_config));
}

template <typename T, typename F>
std::string section(const std::vector<T>& items, F&& body) {
  std::string out = "{";
  for (std::size_t i = 0; i < items.size(); ++i) {
    out += fmt::format("{}\n    {}: {}", i ? "," : "", quoted(controllerModeName(items[i].mode)),
                       body(items[i]));
  }
  return out + (items.empty() ? "}" : "\n  }");
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path.string());
  f << text;
  if (!f) throw std::runtime_error("failed writing " + path.string());
}

}  // namespace

std::string resultsJson(const ExperimentResults& r) {
  std::string out = "{\n  \"settings\": " + settingsJson(r.options);
  if (!r.free_motion.empty()) {
    out +=
        ",\n  \"free_motion\": " + section(r.free_motion, [](const FreeMotionResult& f) {
          return fmt::format("{{\"median_error_m\": {}, \"p90_error_m\": {}, \"max_error_m\": {}}}",
                             num(f.median_error_m), num(f.p90_error_m), num(f.max_error_m));
        });
  }
  if (!r.contact.empty()) {
    out += ",\n  \"contact\": " + section(r.contact, [](const ContactResult& c) {
             std::string stds;
             for (const ContactTrial& t : c.trials)
               stds += (stds.empty() ? "" : ", ") + num(t.force_std_n);
             return fmt::format(
                 "{{\"force_std_n\": [{}], \"mean_force_std_n\": {}, \"unstable_trials\": {}, "
                 "\"peak_force_n\": {}, \"mean_hold_std_n\": {}}}",
                 stds, num(c.mean_force_std_n), c.unstable_trials, num(c.peak_force_n),
                 num(c.mean_hold_std_n));
           });
  }
  if (!r.constraint.empty()) {
    out += ",\n  \"constraint\": " + section(r.constraint, [](const ConstraintResult& c) {
             return fmt::format("{{\"min_distance_m\": {}, \"samples_inside\": {}}}",
                                num(c.min_distance_m), c.samples_inside);
           });
  }
  return out + "\n}\n";
}

std::string detailsJson(const ExperimentResults& r) {
  std::string out = "{\n  \"settings\": " + settingsJson(r.options);
  out +=
      ",\n  \"free_motion\": " + section(r.free_motion, [](const FreeMotionResult& f) {
        return fmt::format(
            "{{\"samples\": {}, \"holds\": {}, \"feedback_fade_ticks\": {}, \"left_running\": {}}}",
            f.errors.size(), f.holds, f.fade_ticks, f.left_running ? "true" : "false");
      });
  out += ",\n  \"contact\": " + section(r.contact, [](const ContactResult& c) {
           std::string trials;
           for (const ContactTrial& t : c.trials) {
             trials += fmt::format(
                 "{}\n      {{\"seed\": {}, \"contact\": {}, \"t_contact_s\": {}, \"force_std_n\": "
                 "{}, "
                 "\"mean_force_n\": {}, \"peak_force_n\": {}, \"contact_losses\": {}, "
                 "\"growth_ratio\": {}, \"hold_std_n\": {}, \"holds\": {}, \"unstable\": {}, "
                 "\"why\": {}}}",
                 trials.empty() ? "" : ",", t.seed, t.contact ? "true" : "false", num(t.t_contact),
                 num(t.force_std_n), num(t.mean_force_n), num(t.peak_force_n), t.contact_losses,
                 num(t.growth_ratio), num(t.hold_std_n), t.holds, t.unstable ? "true" : "false",
                 quoted(t.why));
           }
           return "[" + trials + "]";
         });
  out += ",\n  \"constraint\": " + section(r.constraint, [](const ConstraintResult& c) {
           return fmt::format("{{\"samples\": {}, \"min_target_distance_m\": {}}}", c.samples,
                              num(c.min_target_distance_m));
         });
  return out + "\n}\n";
}

std::string resultsTable(const ExperimentResults& r) {
  std::string out;
  if (!r.free_motion.empty()) {
    out += "free motion: |ee - commanded target| (m)\n";
    out +=
        fmt::format("  {:<14} {:>8} {:>8} {:>8} {:>6}\n", "mode", "median", "p90", "max", "holds");
    for (const FreeMotionResult& f : r.free_motion) {
      out += fmt::format("  {:<14} {:>8.4f} {:>8.4f} {:>8.4f} {:>6}\n", controllerModeName(f.mode),
                         f.median_error_m, f.p90_error_m, f.max_error_m, f.holds);
    }
  }
  if (!r.contact.empty()) {
    out += fmt::format(
        "contact ({}): std of |f| over [0.1, 1.6] s after first contact; hold: detrended std over "
        "[0.6, 1.6] s\n",
        toString(r.options.contact_push));
    out += fmt::format("  {:<14} {:>12} {:>13} {:>10} {:>9}  {}\n", "mode", "mean std (N)",
                       "hold std (N)", "peak (N)", "unstable", "std per trial (N)");
    for (const ContactResult& c : r.contact) {
      std::string stds;
      for (const ContactTrial& t : c.trials) stds += fmt::format("{:.3f} ", t.force_std_n);
      out += fmt::format("  {:<14} {:>12.3f} {:>13.3f} {:>10.2f} {:>6}/{:<2}  {}\n",
                         controllerModeName(c.mode), c.mean_force_std_n, c.mean_hold_std_n,
                         c.peak_force_n, c.unstable_trials, c.trials.size(), stds);
    }
  }
  if (!r.constraint.empty()) {
    out += "constraint: zig-zag through the LiDAR cage\n";
    out += fmt::format("  {:<14} {:>16} {:>15} {:>18}\n", "mode", "min distance (m)",
                       "samples inside", "target min (m)");
    for (const ConstraintResult& c : r.constraint) {
      out += fmt::format("  {:<14} {:>16.4f} {:>9}/{:<5} {:>18.4f}\n", controllerModeName(c.mode),
                         c.min_distance_m, c.samples_inside, c.samples, c.min_target_distance_m);
    }
  }
  return out;
}

std::vector<std::string> writeResults(const ExperimentResults& r, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> files;
  auto put = [&](const std::string& name, const std::string& text) {
    writeFile(fs::path(dir) / name, text);
    files.push_back((fs::path(dir) / name).string());
  };
  put("results.json", resultsJson(r));
  put("details.json", detailsJson(r));
  for (const FreeMotionResult& f : r.free_motion) {
    std::string csv = "t,x_cmd,y_cmd,z_cmd,x_ee,y_ee,z_ee,fx,fy,fz,drift,error\n";
    for (std::size_t i = 0; i < f.t.size(); ++i) {
      csv += fmt::format(
          "{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.3f},{:.3f},{:.3f},{:.6f},"
          "{:.5f}\n",
          f.t[i], f.x_cmd[i].x(), f.x_cmd[i].y(), f.x_cmd[i].z(), f.ee[i].x(), f.ee[i].y(),
          f.ee[i].z(), f.force[i].x(), f.force[i].y(), f.force[i].z(), f.drift[i], f.errors[i]);
    }
    put(fmt::format("free_motion_{}.csv", controllerModeName(f.mode)), csv);
  }
  for (const ContactResult& c : r.contact) {
    std::string csv = "trial,seed,t_since_contact,force_n,rendered_n,drift_m\n";
    for (std::size_t k = 0; k < c.trials.size(); ++k) {
      const ContactTrial& t = c.trials[k];
      for (std::size_t i = 0; i < t.t.size(); ++i) {
        csv += fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.6f}\n", k, t.seed, t.t[i] - t.t_contact,
                           t.force_n[i], t.rendered_n[i], t.drift_m[i]);
      }
    }
    put(fmt::format("contact_{}.csv", controllerModeName(c.mode)), csv);
  }
  for (const ConstraintResult& c : r.constraint) {
    std::string csv = "t,x_cmd,y_cmd,z_cmd,x_ee,y_ee,z_ee,cage_distance\n";
    for (std::size_t i = 0; i < c.t.size(); ++i) {
      csv += fmt::format("{:.4f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f},{:.5f}\n", c.t[i],
                         c.x_cmd[i].x(), c.x_cmd[i].y(), c.x_cmd[i].z(), c.ee[i].x(), c.ee[i].y(),
                         c.ee[i].z(), c.distance[i]);
    }
    put(fmt::format("constraint_{}.csv", controllerModeName(c.mode)), csv);
  }
  // The same traces as one MCAP file, to replay and plot in Foxglove or Lichtblick.
  writeResultsMcap(r, (fs::path(dir) / "run.mcap").string());
  files.push_back((fs::path(dir) / "run.mcap").string());
  writePlots(r, dir, files);
  return files;
}

void writePlots(const ExperimentResults& r, const std::string& dir,
                std::vector<std::string>& files) {
  namespace fs = std::filesystem;
  auto path = [&](const std::string& name) {
    files.push_back((fs::path(dir) / name).string());
    return files.back();
  };
  const char* axis_names[3] = {"x", "y", "z"};
  if (!r.free_motion.empty()) {
    // Per-axis tracking traces: the commanded target and the end effector of every mode.
    std::vector<PlotAxes> axes;
    for (int a = 0; a < 3; ++a) {
      PlotAxes ax{fmt::format("free motion: {} (F_w)", axis_names[a]), "t (s)", "m", {}};
      PlotSeries cmd{"commanded", {}, {}};
      for (std::size_t i = 0; i < r.free_motion[0].t.size(); ++i) {
        cmd.x.push_back(r.free_motion[0].t[i]);
        cmd.y.push_back(r.free_motion[0].x_cmd[i](a));
      }
      ax.series.push_back(std::move(cmd));
      for (const FreeMotionResult& f : r.free_motion) {
        PlotSeries s{controllerModeName(f.mode), {}, {}};
        for (std::size_t i = 0; i < f.t.size(); ++i) {
          s.x.push_back(f.t[i]);
          s.y.push_back(f.ee[i](a));
        }
        ax.series.push_back(std::move(s));
      }
      axes.push_back(std::move(ax));
    }
    savePlotPng(path("free_motion_traces.png"), axes);
    std::vector<std::pair<std::string, std::vector<double>>> groups;
    for (const FreeMotionResult& f : r.free_motion)
      groups.emplace_back(controllerModeName(f.mode), f.errors);
    saveBoxPlotPng(path("free_motion_error_box.png"), "free motion: |ee - commanded target|", "m",
                   groups);
  }
  if (!r.contact.empty()) {
    std::vector<PlotAxes> axes;
    for (const ContactResult& c : r.contact) {
      PlotAxes ax{fmt::format("contact, {}: feedback force", controllerModeName(c.mode)),
                  "t since first contact (s)",
                  "N",
                  {}};
      for (const ContactTrial& t : c.trials) {
        PlotSeries s{fmt::format("seed {}", t.seed), {}, {}};
        for (std::size_t i = 0; i < t.t.size(); ++i) {
          s.x.push_back(t.t[i] - t.t_contact);
          s.y.push_back(t.force_n[i]);
        }
        ax.series.push_back(std::move(s));
      }
      axes.push_back(std::move(ax));
    }
    savePlotPng(path("contact_force.png"), axes, 1200, 260);
    std::vector<std::pair<std::string, std::vector<double>>> groups;
    for (const ContactResult& c : r.contact) {
      std::vector<double> stds;
      for (const ContactTrial& t : c.trials) stds.push_back(t.force_std_n);
      groups.emplace_back(controllerModeName(c.mode), stds);
    }
    saveBoxPlotPng(path("contact_force_std_box.png"), "contact: force std per trial", "N", groups);
  }
  if (!r.constraint.empty()) {
    std::vector<PlotAxes> axes;
    PlotAxes dist{
        "constraint: clearance of the arm to the LiDAR cage (< 0: inside)", "t (s)", "m", {}};
    PlotAxes top{"constraint: zig-zag seen from above (F_w)", "x (m)", "y (m)", {}};
    PlotSeries cmd{"commanded", {}, {}};
    for (std::size_t i = 0; i < r.constraint[0].t.size(); ++i) {
      cmd.x.push_back(r.constraint[0].x_cmd[i].x());
      cmd.y.push_back(r.constraint[0].x_cmd[i].y());
    }
    top.series.push_back(std::move(cmd));
    for (const ConstraintResult& c : r.constraint) {
      dist.series.push_back({controllerModeName(c.mode), c.t, c.distance});
      PlotSeries s{controllerModeName(c.mode), {}, {}};
      for (const Eigen::Vector3d& p : c.ee) {
        s.x.push_back(p.x());
        s.y.push_back(p.y());
      }
      top.series.push_back(std::move(s));
    }
    axes.push_back(std::move(dist));
    axes.push_back(std::move(top));
    savePlotPng(path("constraint_cage.png"), axes, 1200, 420);
  }
}

double parseDurationSeconds(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw std::invalid_argument(option + " '" + text + "': not a duration (e.g. 14ms)");
  }
  const std::string unit = text.substr(used);
  double factor = 0.0;
  if (unit.empty() || unit == "s")
    factor = 1.0;
  else if (unit == "ms")
    factor = 1e-3;
  else if (unit == "us")
    factor = 1e-6;
  else if (unit == "ns")
    factor = 1e-9;
  else
    throw std::invalid_argument(option + " '" + text + "': unknown unit '" + unit +
                                "' (use ns, us, ms or s)");
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(option + " '" + text + "': must be >= 0");
  return value * factor;
}

}  // namespace tether
