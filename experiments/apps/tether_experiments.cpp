// tether_experiments: the paper's three experiments in lockstep simulation, per controller mode.
//   tether_experiments --out DIR
//                      [--only free_motion|contact|constraint|orientation|acceleration|fetch
//                              |walk_and_push]
//                      [--modes baseline,feedforward,augmented,full_feedback,oracle]
//                      [--trajectory FILE.csv] [--impair ...] [--mpc-latency 14ms] [--seed N]
//                      [--duration S] [--trials N] [--passivity LAYER]
//                      [--contact-push into_surface|felt_contact_ramp] [--contact-speed M/S]
//   tether_experiments --sweep full|short --out DIR [--modes augmented] [--duration S]
// Writes DIR/results.json, DIR/details.json and CSV traces, and prints the table; --sweep runs
// the network-impairment sweep instead and writes DIR/table.md and DIR/sweep.png. The extensions
// run only when named: --only orientation (DIR/orientation.json), --only acceleration
// (DIR/acceleration.json, each mode without and with a_d).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "common/config.hpp"
#include "common/log.hpp"
#include "experiments/extension_experiments.hpp"
#include "experiments/fetch.hpp"
#include "experiments/passivity_sweep.hpp"
#include "experiments/results_io.hpp"
#include "experiments/stress_sweep.hpp"
#include "experiments/twist_contact.hpp"
#include "experiments/walk_and_push.hpp"
#include "protocol/impairment_cli.hpp"

namespace {

using namespace tether;

std::vector<ControllerMode> parseModes(const std::string& list) {
  std::vector<ControllerMode> modes;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty()) continue;
    try {
      modes.push_back(parseControllerMode(name));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--modes: ") + e.what());
    }
  }
  if (modes.empty()) throw std::invalid_argument("--modes: no mode given");
  return modes;
}

template <typename T, typename Parse>
std::vector<T> splitList(const std::string& list, const char* option, Parse parse) {
  std::vector<T> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(parse(item));
  }
  if (out.empty()) throw std::invalid_argument(std::string(option) + ": nothing given");
  return out;
}

int parseDelayMs(const std::string& text) {
  std::size_t used = 0;
  int ms = -1;
  try {
    ms = std::stoi(text, &used);
  } catch (const std::exception&) {
  }
  if (used != text.size() || ms < 0 || ms > 10000) {
    throw std::invalid_argument("--sweep-delays: '" + text + "' is not a delay in ms (0..10000)");
  }
  return ms;
}

bool parseVariant(const std::string& text) {
  if (text == "plain") return false;
  if (text == "impaired") return true;
  throw std::invalid_argument("--sweep-variants: '" + text + "' (use plain or impaired)");
}

/// The passivity table's cells, or the ones the --sweep-* options select.
std::vector<PassivityCell> selectedPassivityCells(bool full, const std::string& delays,
                                                  const std::string& variants,
                                                  const std::string& layers) {
  if (delays.empty() && variants.empty() && layers.empty()) return passivityCells(full);
  const std::vector<PassivityCell> table = passivityCells(full);
  std::vector<int> d;
  std::vector<bool> v;
  std::vector<PassivityLayer> l;
  for (const PassivityCell& c : table) {
    if (std::find(d.begin(), d.end(), c.delay_ms) == d.end()) d.push_back(c.delay_ms);
    if (std::find(v.begin(), v.end(), c.impaired) == v.end()) v.push_back(c.impaired);
    if (std::find(l.begin(), l.end(), c.layer) == l.end()) l.push_back(c.layer);
  }
  if (!delays.empty()) d = splitList<int>(delays, "--sweep-delays", parseDelayMs);
  if (!variants.empty()) v = splitList<bool>(variants, "--sweep-variants", parseVariant);
  if (!layers.empty()) l = splitList<PassivityLayer>(layers, "--sweep-layers", parsePassivityLayer);
  return passivityCells(d, v, l);
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Writes each (file name, text) into the directory out, created when missing; throws naming a
/// file it cannot write.
void writeTextFiles(const std::string& out,
                    std::initializer_list<std::pair<const char*, std::string>> files) {
  std::filesystem::create_directories(out);
  for (const auto& [name, text] : files) {
    const std::string path = (std::filesystem::path(out) / name).string();
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
}

/// Each of o's modes at 0 and at 25 ms one way (both directions), in that order:
/// run(options, mode, delay_ms).
template <typename Run>
void atZeroAnd25ms(ExperimentOptions o, Run&& run) {
  for (const double delay_ms : {0.0, 25.0}) {
    o.impairment = LinkImpairment{};
    o.impairment.up.delay = o.impairment.down.delay = secondsToNs(delay_ms * 1e-3);
    for (ControllerMode mode : o.modes) run(o, mode, delay_ms);
  }
}

/// The passivity table over the cells and tasks given: DIR/passivity.{md,json,png} and
/// DIR/passivity_forces.png.
int runPassivitySweep(const ExperimentOptions& o, const std::vector<PassivityCell>& cells,
                      const std::vector<ContactTask>& tasks, const std::string& out) {
  std::vector<PassivityRow> rows;
  const auto t0 = std::chrono::steady_clock::now();
  for (const PassivityCell& cell : cells) {
    for (const PassivityRow& r : runPassivityCell(o, cell, tasks)) {
      rows.push_back(r);
      std::fprintf(stderr,
                   "[%6.1f s] %-32s %-9s %-11s %d/%d unstable, std %.2f N, mean %.1f N, "
                   "felt %.2f, mismatch %.2f, drift %.1f mm (after %.2f), free %.2f mm\n",
                   since(t0), cell.impairment_name.c_str(), toString(cell.layer), toString(r.task),
                   r.unstable, r.trials, r.mean_force_std_n, r.mean_force_n,
                   r.rendered_over_measured, r.transparency, 1e3 * r.drift_pressing_m,
                   1e3 * r.drift_after_release_m, 1e3 * r.free_median_error_m);
    }
  }
  compareRows(rows);
  const std::string table = passivityTableMarkdown(rows);
  writeTextFiles(out, {{"passivity.md", table}, {"passivity.json", passivityJson(rows)}});
  const auto file = [&](const char* name) {
    return (std::filesystem::path(out) / name).string();
  };
  savePassivityPlot(rows, file("passivity.png"));
  savePassivityForcePlot(rows, file("passivity_forces.png"));
  std::printf("%swrote %s, %s, %s and %s in %.0f s\n", table.c_str(), file("passivity.md").c_str(),
              file("passivity.json").c_str(), file("passivity.png").c_str(),
              file("passivity_forces.png").c_str(), since(t0));
  return 0;
}

/// The twist against a contact at 0 and 25 ms one way, the modes side by side: DIR/twist.md and
/// DIR/twist.json.
int runTwistSweep(const ExperimentOptions& options, const std::string& out) {
  std::vector<TwistResult> results;
  const auto t0 = std::chrono::steady_clock::now();
  atZeroAnd25ms(options, [&](const ExperimentOptions& o, ControllerMode mode, double delay_ms) {
    const TwistResult& r = results.emplace_back(runTwist(o, mode));
    std::fprintf(stderr,
                 "[%6.1f s] twist %2.0f ms %-13s %d/%zu unstable, torque %.3f N m, "
                 "rendered/measured %.3f (worst %.3f)\n",
                 since(t0), delay_ms, controllerModeName(mode), r.unstable_trials, r.trials.size(),
                 r.mean_measured_torque_nm, r.mean_rendered_over_measured,
                 r.worst_rendered_over_measured);
  });
  const std::string table = twistTableMarkdown(results);
  writeTextFiles(out, {{"twist.md", table}, {"twist.json", twistJson(results)}});
  std::printf("%swrote twist.md and twist.json to %s in %.0f s\n", table.c_str(), out.c_str(),
              since(t0));
  return 0;
}

/// The network-impairment sweep: DIR/table.md and DIR/sweep.png.
int runImpairmentSweep(const ExperimentOptions& o, bool full, const std::string& out) {
  std::vector<SweepRow> rows;
  const auto t0 = std::chrono::steady_clock::now();
  for (const SweepCell& cell : sweepCells(full)) {
    for (ControllerMode mode : o.modes) {
      rows.push_back(runSweepCell(o, cell, mode));
      const SweepRow& r = rows.back();
      std::fprintf(stderr, "[%6.1f s] %-32s %-13s median %.4f m, force std %.3f N, %s\n", since(t0),
                   cell.name.c_str(), controllerModeName(mode), r.median_error_m, r.force_std_n,
                   r.stable ? "stable" : r.why.c_str());
    }
  }
  std::filesystem::create_directories(out);
  const std::string table = sweepTableMarkdown(rows);
  const std::string path = (std::filesystem::path(out) / "table.md").string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "# Impairment sweep (lockstep, free motion %.0f s + one contact trial)\n\n%s",
               o.free_motion_s, table.c_str());
  std::fclose(f);
  const std::string png = (std::filesystem::path(out) / "sweep.png").string();
  saveSweepPlot(rows, png);
  std::printf("%swrote %s and %s\n", table.c_str(), path.c_str(), png.c_str());
  return 0;
}

/// The extensions' experiments (--only orientation | acceleration), each mode side by side.
int runExtension(const ExperimentOptions& o, const std::string& only, const std::string& out,
                 const OrientationMotion& pose, const ReversalMotion& strokes) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> files;
  std::string table;
  if (only == "orientation") {
    const OrientationMotion& motion = pose;
    std::vector<OrientationResult> results;
    for (ControllerMode mode : o.modes) {
      results.push_back(runOrientation(o, mode, motion));
      std::fprintf(stderr, "[%6.1f s] orientation %-13s median angle %.4f rad\n", since(t0),
                   controllerModeName(mode), results.back().median_angle_rad);
    }
    // The same motion from a device without a wrist: today's position figures, to compare with.
    OrientationMotion position_only = motion;
    position_only.wrist = false;
    results.push_back(runOrientation(o, ControllerMode::kAugmented, position_only));
    files = writeOrientationResults(results, motion, out);
    table = orientationTable(results);
  } else {
    const ReversalMotion& motion = strokes;
    std::vector<ReversalResult> results;
    for (ControllerMode mode : o.modes) {
      for (bool a_d : {false, true}) {
        results.push_back(runReversals(o, mode, a_d, motion));
        std::fprintf(stderr,
                     "[%6.1f s] reversals   %-13s a_d %-3s median %.4f m, overshoot %.4f m\n",
                     since(t0), controllerModeName(mode), a_d ? "yes" : "no",
                     results.back().median_error_m, results.back().mean_overshoot_m);
      }
    }
    files = writeReversalResults(results, motion, out);
    table = reversalTable(results);
  }
  std::printf("%swrote %zu files to %s in %.1f s\n", table.c_str(), files.size(), out.c_str(),
              since(t0));
  return 0;
}

/// Walking while teleoperating (--only fetch): every mode walking, and augmented standing.
int runFetchExperiment(const ExperimentOptions& o, const std::string& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<FetchResult> runs;
  for (ControllerMode mode : o.modes) {
    runs.push_back(runFetch(o, mode, true));
    std::fprintf(stderr, "[%6.1f s] fetch       %-13s walking median %.4f m\n", since(t0),
                 controllerModeName(mode), runs.back().walking_median_m);
  }
  runs.push_back(runFetch(o, ControllerMode::kAugmented, false));
  for (ControllerMode mode : o.modes) {
    runs.push_back(runFetch(o, mode, true, FetchDrive::kRateBand));
    std::fprintf(stderr, "[%6.1f s] fetch band  %-13s walking median %.4f m\n", since(t0),
                 controllerModeName(mode), runs.back().walking_median_m);
  }
  const std::vector<WalkTrialResult> trials = runWalkTrials(o, o.walk_trials);
  const std::string path = writeFetch(runs, trials, out);
  int falls = 0, standing = 0;
  double worst_slip = 0.0, worst_end = 0.0;
  for (const WalkTrialResult& t : trials) {
    falls += t.fell ? 1 : 0;
    standing += t.standing_at_end ? 1 : 0;
    worst_slip = std::max(worst_slip, t.max_slip_m);
    worst_end = std::max(worst_end, t.end_error_m);
  }
  std::printf(
      "%srandom targets up to 2 m (augmented, seed %llu): %zu trials, %d falls, %d standing at the "
      "end, largest stance foot slip %.4f m, largest end error %.4f m\nwrote %s in %.1f s\n",
      fetchTable(runs).c_str(), static_cast<unsigned long long>(o.seed), trials.size(), falls,
      standing, worst_slip, worst_end, path.c_str(), since(t0));
  return 0;
}

/// Walking to the block and pushing it (--only walk_and_push): each mode at 0 and 25 ms one way;
/// walk_and_push.md and walk_and_push.json.
int runWalkAndPushExperiment(const ExperimentOptions& options, const std::string& out) {
  std::vector<WalkAndPushResult> results;
  const auto t0 = std::chrono::steady_clock::now();
  atZeroAnd25ms(options, [&](const ExperimentOptions& o, ControllerMode mode, double delay_ms) {
    const WalkAndPushResult& r = results.emplace_back(runWalkAndPush(o, mode));
    std::fprintf(stderr,
                 "[%6.1f s] walk and push %2.0f ms %-13s %d/%zu unstable, %d falls, walking "
                 "median %.4f m, rendered/measured %.3f\n",
                 since(t0), delay_ms, controllerModeName(mode), r.unstable_trials, r.trials.size(),
                 r.falls, r.walking_median_m, r.mean_rendered_over_measured);
  });
  const std::string table = walkAndPushTable(results);
  writeTextFiles(out,
                 {{"walk_and_push.md", table}, {"walk_and_push.json", walkAndPushJson(results)}});
  std::printf("%swrote walk_and_push.md and walk_and_push.json to %s in %.0f s\n", table.c_str(),
              out.c_str(), since(t0));
  return 0;
}

/// The paper's experiments (all, or the one --only names): results.json and the traces.
int runExperiments(const ExperimentOptions& o, const std::string& only, const std::string& out,
                   const OrientationMotion& pose, const ReversalMotion& strokes) {
  if (only == "orientation" || only == "acceleration") {
    return runExtension(o, only, out, pose, strokes);
  }
  if (only == "fetch") return runFetchExperiment(o, out);
  if (only == "walk_and_push") return runWalkAndPushExperiment(o, out);
  ExperimentResults results;
  results.options = o;
  const auto t0 = std::chrono::steady_clock::now();
  for (ControllerMode mode : o.modes) {
    const char* name = controllerModeName(mode);
    if (only.empty() || only == "free_motion") {
      results.free_motion.push_back(runFreeMotion(o, mode));
      std::fprintf(stderr, "[%6.1f s] free motion %-13s median %.4f m\n", since(t0), name,
                   results.free_motion.back().median_error_m);
    }
    if (only.empty() || only == "contact") {
      results.contact.push_back(runContact(o, mode));
      std::fprintf(stderr, "[%6.1f s] contact     %-13s mean std %.3f N, %d unstable\n", since(t0),
                   name, results.contact.back().mean_force_std_n,
                   results.contact.back().unstable_trials);
    }
    if (only.empty() || only == "constraint") {
      results.constraint.push_back(runConstraint(o, mode));
      std::fprintf(stderr, "[%6.1f s] constraint  %-13s min distance %.4f m\n", since(t0), name,
                   results.constraint.back().min_distance_m);
    }
  }
  const std::vector<std::string> files = writeResults(results, out);
  std::printf("%s", resultsTable(results).c_str());
  std::printf(
      "wrote %zu files to %s (results.json, details.json, CSV traces, run.mcap) in %.1f s\n",
      files.size(), out.c_str(), since(t0));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, only, modes = "baseline,feedforward,augmented,full_feedback,oracle";
  std::string latency = "14ms", log_level = "warn", sweep;
  ExperimentOptions o;
  ImpairmentOptions impair;
  CLI::App app{"Tether experiments: free motion, contact stability, constraint (lockstep)"};
  app.add_option("--out", out, "output directory")->required();
  app.add_option("--only", only,
                 "run one experiment (orientation, acceleration, fetch and walk_and_push run only "
                 "when named)")
      ->check(CLI::IsMember({"free_motion", "contact", "constraint", "orientation", "acceleration",
                             "fetch", "walk_and_push"}));
  CLI::Option* modes_option = app.add_option("--modes", modes, "comma-separated controller modes");
  app.add_option("--sweep", sweep,
                 "a sweep instead of the experiments: impairments (full, short), passivity "
                 "(passivity, passivity_short) or the twist against a contact (twist)")
      ->check(CLI::IsMember({"full", "short", "passivity", "passivity_short", "twist"}));
  app.add_option("--trajectory", o.trajectory_csv,
                 "free motion: the operator's intended motion, CSV t,x,y,z[,clutch] in F_h");
  addImpairmentOptions(app, impair);
  app.add_option("--mpc-latency", latency, "emulated MPC latency (e.g. 14ms: the paper's 70 Hz)");
  app.add_option("--seed", o.seed, "seed of the free motion and of the first contact trial");
  app.add_option("--duration", o.free_motion_s, "free-motion seconds (scored, after 1 s warm-up)")
      ->check(CLI::PositiveNumber);
  app.add_option("--trials", o.contact_trials,
                 "contact trials per mode (walk_and_push: per mode and delay)")
      ->check(CLI::PositiveNumber);
  app.add_option("--walk-trials", o.walk_trials,
                 "fetch: seeded trials of random targets up to 2 m away (augmented, walking)")
      ->check(CLI::NonNegativeNumber);
  std::string passivity = "off";
  CLI::Option* passivity_option =
      app.add_option("--passivity", passivity,
                     "the passivity layer: off, one_port (at the device) or two_port (both ends)")
          ->check(CLI::IsMember({"off", "one_port", "two_port"}));
  std::string contact_push = toString(o.contact_push);
  app.add_option("--contact-push", contact_push,
                 "contact trials: into_surface (goal beyond the surface, the paper's trial) or "
                 "felt_contact_ramp (operator.yaml's scripted push)")
      ->check(CLI::IsMember({"into_surface", "felt_contact_ramp"}));
  app.add_option("--contact-speed", o.contact_approach_speed_m_s,
                 "contact trials: device approach speed in m/s (0: operator.yaml's push)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--robot-config", o.robot_config, "robot server settings (deploy/robot.yaml)");
  app.add_option("--sim-config", o.sim_config, "simulator settings (deploy/sim.yaml)");
  app.add_option("--operator-config", o.operator_config,
                 "operator settings (deploy/operator.yaml)");
  std::string sweep_delays, sweep_layers, sweep_tasks = "steady_push,tap,slide";
  std::string sweep_variants;
  app.add_option("--sweep-delays", sweep_delays,
                 "--sweep passivity: one-way delays in ms, comma-separated (default: the table's)");
  app.add_option("--sweep-variants", sweep_variants,
                 "--sweep passivity: plain, impaired (10 ms jitter, 5 % loss) or plain,impaired");
  app.add_option("--sweep-layers", sweep_layers,
                 "--sweep passivity: layers, comma-separated (default: the table's)");
  app.add_option("--sweep-tasks", sweep_tasks,
                 "--sweep passivity: contact tasks, comma-separated (steady_push, tap, slide)");
  OrientationMotion pose;
  ReversalMotion strokes;
  app.add_option("--pose-move", pose.move_s, "orientation: seconds of each reach")
      ->check(CLI::PositiveNumber);
  app.add_option("--pose-hold", pose.hold_s, "orientation: seconds held between reaches")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--pose-angle", pose.max_angle_rad, "orientation: largest turn of the wrist (rad)")
      ->check(CLI::Range(0.01, 3.0));
  app.add_option("--pose-profile", pose.profile,
                 "orientation: the quadruped's profile, the reaches start from its nominal posture "
                 "(default: its wrist bent, " +
                     std::string(kWristBentProfile) + "; shipped: deploy/robots)");
  app.add_option("--reversal-time", strokes.reversal_s,
                 "acceleration: seconds the velocity takes to reverse")
      ->check(CLI::PositiveNumber);
  app.add_option("--stroke-speed", strokes.speed_m_s, "acceleration: device stroke speed (m/s)")
      ->check(CLI::PositiveNumber);
  app.add_option("--log-level", log_level, logLevelNames());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    setLogLevel(log_level);
    o.modes = parseModes(modes);
    o.contact_push = parseContactPush(contact_push);
    o.passivity = parsePassivityLayer(passivity);
    o.impairment = impair.parse();
    o.mpc_latency_s = parseDurationSeconds(latency, "--mpc-latency");
    if (only == "walk_and_push") {
      if (!impair.both.empty() || !impair.up.empty() || !impair.down.empty())
        throw std::invalid_argument("--only walk_and_push sets the delays itself; drop --impair");
      // Contact under delay: two_port (the deployed layer) unless told otherwise, the paper's
      // four modes unless told.
      if (passivity_option->count() == 0) o.passivity = PassivityLayer::kTwoPort;
      if (modes_option->count() == 0) {
        o.modes = {ControllerMode::kBaseline, ControllerMode::kFeedforward,
                   ControllerMode::kFullFeedback, ControllerMode::kAugmented};
      }
    }
    if (pose.profile == "shipped") pose.profile.clear();
    if (sweep == "twist") {
      if (!impair.both.empty() || !impair.up.empty() || !impair.down.empty())
        throw std::invalid_argument("--sweep twist sets the delays itself; drop --impair");
      // The twist is the rotational passivity axes' experiment: two_port unless told otherwise.
      if (passivity_option->count() == 0) o.passivity = PassivityLayer::kTwoPort;
      return runTwistSweep(o, out);
    }
    if (sweep == "passivity" || sweep == "passivity_short") {
      if (!impair.both.empty() || !impair.up.empty() || !impair.down.empty())
        throw std::invalid_argument("--sweep sets the impairments itself; drop --impair");
      return runPassivitySweep(
          o,
          selectedPassivityCells(sweep == "passivity", sweep_delays, sweep_variants, sweep_layers),
          splitList<ContactTask>(sweep_tasks, "--sweep-tasks", parseContactTask), out);
    }
    if (!sweep.empty()) {
      if (modes_option->count() == 0) o.modes = {ControllerMode::kAugmented};
      if (!impair.both.empty() || !impair.up.empty() || !impair.down.empty())
        throw std::invalid_argument("--sweep sets the impairments itself; drop --impair");
      return runImpairmentSweep(o, sweep == "full", out);
    }
    return runExperiments(o, only, out, pose, strokes);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "tether_experiments: config %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "tether_experiments: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tether_experiments: %s\n", e.what());
    return 1;
  }
}
