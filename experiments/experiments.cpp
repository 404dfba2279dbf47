#include "experiments/experiments.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "common/deploy_files.hpp"
#include "experiments/contact_tasks.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "protocol/random.hpp"

namespace tether {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

double detrendedStd(const std::vector<double>& x, const std::vector<double>& y, std::size_t begin,
                    std::size_t end) {
  const std::size_t n = end - begin;
  if (n < 3) return 0.0;
  double mx = 0, my = 0;
  for (std::size_t i = begin; i < end; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = begin; i < end; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  const double slope = sxx > 0 ? sxy / sxx : 0.0;
  double ss = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double r = y[i] - my - slope * (x[i] - mx);
    ss += r * r;
  }
  return std::sqrt(ss / n);
}

WorldConfig baseWorld(const ExperimentOptions& options, ControllerMode mode) {
  const BaseSettings base = loadBaseSettings(options);
  WorldConfig config;
  config.server = base.server;
  config.server.teleop.mpc.mode = mode;
  config.sim = base.sim;
  config.op = base.op;
  config.op.loop.passivity = options.passivity;
  config.server.passivity = options.passivity;
  config.impairment = options.impairment;
  // The robot's target freshness limit: robot.yaml's, raised to the link's one-way delay + 3 x
  // jitter + 50 ms when that is longer (a 200 ms link would otherwise have every target stale).
  const ImpairmentConfig& up = options.impairment.up;
  config.server.safety.target_max_age_s =
      std::max(config.server.safety.target_max_age_s, nsToSeconds(up.delay + 3 * up.jitter) + 0.05);
  return config;
}

Eigen::Vector3d nominalEndEffector(const SimSettings& sim) {
  SimClock clock;
  SimSettings s = sim;
  s.block_enabled = false;
  InProcessRobot robot(s, clock);
  return robot.world().linkPose("ee").translation;
}

const char* toString(ContactPush push) {
  switch (push) {
    case ContactPush::kIntoSurface:
      return "into_surface";
    case ContactPush::kFeltContactRamp:
      return "felt_contact_ramp";
  }
  return "unknown";
}

ContactPush parseContactPush(const std::string& name) {
  for (ContactPush p : {ContactPush::kIntoSurface, ContactPush::kFeltContactRamp}) {
    if (name == toString(p)) return p;
  }
  throw std::invalid_argument("unknown contact push '" + name +
                              "' (use into_surface or felt_contact_ramp)");
}

const char* toString(ContactTask task) {
  switch (task) {
    case ContactTask::kSteadyPush:
      return "steady_push";
    case ContactTask::kTap:
      return "tap";
    case ContactTask::kSlide:
      return "slide";
  }
  return "unknown";
}

ContactTask parseContactTask(const std::string& name) {
  for (ContactTask t : {ContactTask::kSteadyPush, ContactTask::kTap, ContactTask::kSlide}) {
    if (name == toString(t)) return t;
  }
  throw std::invalid_argument("unknown contact task '" + name +
                              "' (use steady_push, tap or slide)");
}

BaseSettings loadBaseSettings(const ExperimentOptions& options) {
  BaseSettings b;
  b.server = loadServerSettings(options.robot_config.empty() ? deployFile("robot.yaml")
                                                             : options.robot_config);
  // The paper's experiments are on the shipped quadruped, whatever robot.yaml names.
  b.server.selectRobot(shippedRobotUrdf("quadruped_manipulator"), "");
  b.server.teleop.mpc.threads = 1;  // deterministic and light on a shared machine
  b.server.mpc_latency_s = options.mpc_latency_s;
  b.sim = loadSimSettings(options.sim_config.empty() ? deployFile("sim.yaml") : options.sim_config);
  useRobotSetup(b.sim, *b.server.robot);
  b.op = loadOperatorSettings(options.operator_config.empty() ? deployFile("operator.yaml")
                                                              : options.operator_config);
  return b;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return values[lo] + frac * (values[hi] - values[lo]);
}

double standardDeviation(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(values.size()));
}

// ---------------------------------------------------------------------------------------------
FreeMotionResult runFreeMotion(const ExperimentOptions& options, ControllerMode mode) {
  WorldConfig config = baseWorld(options, mode);
  std::unique_ptr<IntendedTrajectory> motion;
  if (!options.trajectory_csv.empty()) {
    motion = std::make_unique<SampledTrajectory>(loadTrajectoryCsv(options.trajectory_csv));
  } else {
    motion = makeSmoothRandom(options.seed, options.free_motion_amplitude_m,
                              options.free_motion_bandwidth_hz);
  }
  config.human = std::make_shared<HumanOperatorModel>(config.op.hand, std::move(motion));
  config.expected_s = options.warmup_s + options.free_motion_s;
  ExperimentWorld world(std::move(config));
  world.run(options.warmup_s + options.free_motion_s);

  FreeMotionResult r;
  r.mode = mode;
  for (const WorldSample& s : world.samples()) {
    if (s.mode != ServerMode::kRunning) r.left_running = r.left_running || s.t >= options.warmup_s;
    if (s.t < options.warmup_s || !s.operator_known) continue;
    r.t.push_back(s.t);
    r.x_cmd.push_back(s.x_cmd);
    r.ee.push_back(s.ee_true);
    r.force.push_back(s.force);
    r.drift.push_back(s.drift.norm());
    r.errors.push_back((s.ee_true - s.x_cmd).norm());
  }
  if (r.errors.empty()) throw std::runtime_error("free motion: no sample was scored");
  r.median_error_m = quantile(r.errors, 0.5);
  r.p90_error_m = quantile(r.errors, 0.9);
  r.max_error_m = *std::max_element(r.errors.begin(), r.errors.end());
  r.holds = world.holdsSinceStart();
  r.fade_ticks = world.feedbackFadeTicks();
  std::vector<double> rtt;
  for (TimeNs v : world.haptic().roundTrips()) rtt.push_back(nsToSeconds(v));
  r.rtt_median_s = quantile(rtt, 0.5);
  const ImpairmentModel& up = world.link().upModel();
  r.up_loss_ratio =
      up.submitted() ? static_cast<double>(up.lost()) / static_cast<double>(up.submitted()) : 0.0;
  return r;
}

// ---------------------------------------------------------------------------------------------
WindowSpread windowSpread(const std::vector<double>& t, const std::vector<double>& y, double w0,
                          double w1) {
  WindowSpread spread;
  std::size_t first_begin = t.size(), first_end = 0, last_begin = t.size(), last_end = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < w0 || t[i] > w1) continue;
    spread.values.push_back(y[i]);
    if (t[i] < w0 + 0.5) {
      first_begin = std::min(first_begin, i);
      first_end = i + 1;
    }
    if (t[i] >= w1 - 0.5) {
      last_begin = std::min(last_begin, i);
      last_end = i + 1;
    }
  }
  spread.first = first_end > first_begin ? detrendedStd(t, y, first_begin, first_end) : 0.0;
  spread.last = last_end > last_begin ? detrendedStd(t, y, last_begin, last_end) : 0.0;
  spread.growth = spread.first > 0 ? spread.last / spread.first : (spread.last > 0 ? kNaN : 1.0);
  return spread;
}

std::pair<double, double> contactWindow(const ContactTrial& trial) {
  if (trial.window_end > trial.window_begin) return {trial.window_begin, trial.window_end};
  return {trial.t_contact + 0.1, trial.t_contact + 1.6};
}

void judgeContact(ContactTrial& trial) {
  trial.unstable = false;
  trial.why.clear();
  if (!trial.contact) {
    trial.unstable = true;
    trial.why = "no contact";
    return;
  }
  const auto [w0, w1] = contactWindow(trial);
  const WindowSpread spread = windowSpread(trial.t, trial.force_n, w0, w1);
  trial.force_std_n = standardDeviation(spread.values);
  double mean = 0.0;
  for (double f : spread.values) mean += f;
  trial.mean_force_n =
      spread.values.empty() ? 0.0 : mean / static_cast<double>(spread.values.size());
  const double first = spread.first, last = spread.last;
  trial.growth_ratio = spread.growth;
  std::size_t hold_begin = trial.t.size(), hold_end = 0;
  for (std::size_t i = 0; i < trial.t.size(); ++i) {
    if (trial.t[i] < w1 - 1.0 || trial.t[i] > w1) continue;
    hold_begin = std::min(hold_begin, i);
    hold_end = i + 1;
  }
  trial.hold_std_n =
      hold_end > hold_begin ? detrendedStd(trial.t, trial.force_n, hold_begin, hold_end) : 0.0;
  if (trial.task == ContactTask::kTap) {
    if (trial.strikes > 2) {
      trial.unstable = true;
      trial.why = "struck " + std::to_string(trial.strikes) + " times";
    }
  } else if (trial.contact_losses >= 2) {
    trial.unstable = true;
    trial.why = "contact lost " + std::to_string(trial.contact_losses) + " times";
  } else if (trial.task == ContactTask::kSteadyPush && last > 1.5 * first && last > 0.5) {
    trial.unstable = true;
    trial.why = "oscillation grows";
  }
}

namespace {

/// The measured force one feedback delay before sample i (what the rendered force of sample i
/// answers), or NaN before the run's start.
double measuredBefore(const std::vector<WorldSample>& samples, std::size_t i, std::ptrdiff_t lag) {
  const auto j = static_cast<std::ptrdiff_t>(i) - lag;
  return j < 0 ? kNaN : samples[static_cast<std::size_t>(j)].force.norm();
}

/// Separate contacts of >= 10 ms (4 ticks at 400 Hz) in [t0, t1].
int countStrikes(const std::vector<WorldSample>& samples, double t0, double t1) {
  int strikes = 0, touching = 0;
  for (const WorldSample& s : samples) {
    if (s.t < t0 || s.t > t1) continue;
    touching = s.tool_contact ? touching + 1 : 0;
    if (touching == 4) ++strikes;
  }
  return strikes;
}

}  // namespace

void scoreContactWindow(ExperimentWorld& world, const ExperimentOptions& options,
                        ContactTrial& trial) {
  const double t_contact = trial.t_contact;
  const auto [w0, w1] = contactWindow(trial);
  // The felt fraction of a steady push is judged once the impact is over.
  const double felt0 = trial.task == ContactTask::kSteadyPush ? t_contact + 0.5 : w0;
  const double feedback_delay_s = nsToSeconds(options.impairment.down.delay);
  const double tick_s = nsToSeconds(world.server().tickPeriod());
  const auto lag = static_cast<std::ptrdiff_t>(std::llround(feedback_delay_s / tick_s));
  const std::vector<WorldSample>& samples = world.samples();
  std::vector<double> mismatch;
  double felt = 0.0, measured_sum = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const WorldSample& s = samples[i];
    trial.drift_max_m = std::max(trial.drift_max_m, s.drift.norm());
    if (s.t < w0 || s.t > w1) continue;
    if (s.t >= felt0) trial.drift_pressing_m = std::max(trial.drift_pressing_m, s.drift.norm());
    const double measured = measuredBefore(samples, i, lag);
    if (!std::isfinite(measured)) continue;
    if (measured > 1.0) {
      mismatch.push_back(std::abs(s.force_rendered_world.norm() - measured) / measured);
    }
    if (s.t >= felt0) {
      felt += s.force_rendered_world.norm();
      measured_sum += measured;
    }
  }
  trial.transparency = quantile(mismatch, 0.5);
  trial.rendered_over_measured = measured_sum > 0 ? felt / measured_sum : kNaN;
  trial.strikes = countStrikes(samples, t_contact, t_contact + 1.0);
  int losses = 0;
  int apart = 0;
  bool left_running = false;
  for (const WorldSample& s : samples) {
    if (s.t < t_contact - 0.2) continue;
    if (s.t > w1) break;
    trial.t.push_back(s.t);
    const double f = s.force.norm();
    trial.force_n.push_back(f);
    trial.rendered_n.push_back(s.force_rendered_world.norm());
    trial.drift_m.push_back(s.drift.norm());
    if (s.t >= t_contact) trial.peak_force_n = std::max(trial.peak_force_n, f);
    if (s.t >= t_contact && s.mode != ServerMode::kRunning) left_running = true;
    if (s.t < w0) continue;
    // A separation counts once it lasts 10 ms (4 ticks at 400 Hz).
    apart = s.tool_contact ? 0 : apart + 1;
    if (apart == 4) ++losses;
  }
  trial.contact_losses = losses;
  judgeContact(trial);
  if (left_running && !trial.unstable) {
    trial.unstable = true;
    trial.why = "server left running";
  }
}

ContactTrial runContactTrial(const ExperimentOptions& options, ControllerMode mode,
                             std::uint64_t seed, const ContactScene& scene) {
  WorldConfig config = baseWorld(options, mode);
  Random rng(seed, 7);
  const double gap = scene.gap_m + 0.02 * (rng.uniform() - 0.5);
  const Eigen::Vector3d ee0 = nominalEndEffector(config.sim);
  placeBlock(config, scene, ee0.x() + gap);
  const auto [push, hand] = seededPush(options, config, rng, seed);
  const ContactTask task = options.contact_push == ContactPush::kIntoSurface
                               ? options.contact_task
                               : ContactTask::kSteadyPush;
  // The geometry is completed by the factory (the face seen from the settled robot); the window
  // below reads it, so it lives beside the trial.
  auto geometry_ptr = std::make_shared<ContactTaskGeometry>();
  ContactTaskGeometry& geometry = *geometry_ptr;
  geometry.direction = push.direction.normalized();
  geometry.lateral = Eigen::Vector3d::UnitZ().cross(geometry.direction).normalized();
  geometry.speed_m_s = push.approach_speed_m_s;
  geometry.release = options.contact_release;
  if (options.contact_push == ContactPush::kFeltContactRamp) {
    config.human = std::make_shared<HumanOperatorModel>(hand, push);
  } else {
    // The goal: the block's face (seen from the settled end effector, along the push direction
    // mapped to F_r) plus the depth at which the hand's spring pushes with the target force.
    const double scale = config.op.loop.coupling.scale;
    const Eigen::Matrix3d R_rh = config.op.loop.coupling.device_to_robot;
    const double face_x = config.sim.block.position_world.x() - 0.5 * scene.size.x();
    config.human_factory = [=](const ExperimentWorld& w) {
      ContactTaskGeometry& g = *geometry_ptr;
      placeOnFace(g, w, face_x, scale, R_rh, push, hand);
      return std::make_shared<HumanOperatorModel>(
          hand, std::make_unique<SampledTrajectory>(contactTaskPoints(task, g), toString(task)));
    };
  }
  config.expected_s = 8.0;
  ExperimentWorld world(std::move(config));

  ContactTrial trial;
  trial.seed = seed;
  trial.task = task;
  double t_contact = -1.0;
  double window_end = 0.0;
  const bool release = options.contact_release && options.contact_push == ContactPush::kIntoSurface;
  double t_left = -1.0;  // release: the tool left the block after the window
  bool window_done = false;
  bool have_release_drift = false;
  const bool done = world.runUntil(release ? 16.0 : 10.0, [&](const WorldSample& s) {
    if (const PassivityController* pc = world.haptic().passivity()) {
      trial.min_passivity_energy_j = std::min(trial.min_passivity_energy_j, pc->energy());
    }
    if (t_contact < 0 && s.tool_contact) {
      t_contact = s.t;
      window_end = contactTaskWindow(task, *geometry_ptr, t_contact).second;
    }
    window_done = window_done || (t_contact >= 0 && s.t >= window_end);
    if (!release) return window_done;
    if (window_done && t_left < 0 && !s.tool_contact && s.t > window_end + 0.2) t_left = s.t;
    if (t_left >= 0 && s.t >= t_left + 1.0 && !have_release_drift) {
      trial.drift_after_release_m = s.drift.norm();
      have_release_drift = true;
    }
    return t_left >= 0 && s.t >= t_left + options.contact_release_s;
  });
  trial.contact = release ? window_done : done;
  trial.released = release && done;
  trial.t_contact = t_contact;
  trial.holds = world.holdsSinceStart();
  if (const PassivityController* pc = world.haptic().passivity()) {
    trial.passivity_dissipated_j = pc->dissipated();
    trial.passivity_active_ticks = pc->activeTicks();
  }
  if (release && !trial.released) trial.drift_after_release_m = kNaN;
  if (!trial.contact) {
    judgeContact(trial);
    return trial;
  }
  std::tie(trial.window_begin, trial.window_end) =
      contactTaskWindow(task, *geometry_ptr, t_contact);
  scoreContactWindow(world, options, trial);
  return trial;
}

ContactResult runContact(const ExperimentOptions& options, ControllerMode mode) {
  ContactResult r;
  r.mode = mode;
  double sum = 0.0, hold_sum = 0.0;
  for (int k = 0; k < options.contact_trials; ++k) {
    r.trials.push_back(
        runContactTrial(options, mode, options.seed + static_cast<std::uint64_t>(k)));
    const ContactTrial& t = r.trials.back();
    sum += t.force_std_n;
    hold_sum += t.hold_std_n;
    r.unstable_trials += t.unstable ? 1 : 0;
    r.peak_force_n = std::max(r.peak_force_n, t.peak_force_n);
  }
  r.mean_force_std_n = r.trials.empty() ? 0.0 : sum / static_cast<double>(r.trials.size());
  r.mean_hold_std_n = r.trials.empty() ? 0.0 : hold_sum / static_cast<double>(r.trials.size());
  return r;
}

// ---------------------------------------------------------------------------------------------
ConstraintResult runConstraint(const ExperimentOptions& options, ControllerMode mode) {
  WorldConfig config = baseWorld(options, mode);
  // The zig-zag goes behind the arm over the base: a bigger device workspace (the paper's
  // operator would re-index with the clutch) and the coupling's limits opened to the server's.
  config.op.sim_device.specs.workspace_radius_m = 0.5;
  config.op.loop.coupling.target_min_robot = config.server.safety.workspace_min_robot;
  config.op.loop.coupling.target_max_robot = config.server.safety.workspace_max_robot;
  config.record_cage = true;
  const double scale = config.op.loop.coupling.scale;
  const Eigen::Matrix3d R_rh = config.op.loop.coupling.device_to_robot;
  config.human_factory = [scale, R_rh, hand = config.op.hand](const ExperimentWorld& w) {
    // Waypoints of the target in F_r around the cage centre c: approach its front, then four
    // strokes side to side (+-0.15 m) while moving back 0.4 m; the middle stroke crosses c.
    const Eigen::Vector3d ee = w.worldToRobotFrame(w.simWorld().linkPose("ee").translation);
    const Eigen::Vector3d c = w.worldToRobotFrame(w.simWorld().linkPose("lidar_cage").translation);
    std::vector<SampledTrajectory::Point> points;
    auto add = [&](double t, const Eigen::Vector3d& target_r) {
      const Eigen::Vector3d device = R_rh.transpose() * (target_r - ee) / scale;
      points.push_back({t, device, true});
    };
    add(0.0, ee);
    add(0.5, ee);
    for (int k = 0; k <= 4; ++k) {
      add(3.0 + 1.5 * k, c + Eigen::Vector3d(0.25 - 0.1 * k, k % 2 == 0 ? -0.15 : 0.15, 0.0));
    }
    add(12.0, ee);
    add(13.0, ee);
    return std::make_shared<HumanOperatorModel>(
        hand, std::make_unique<SampledTrajectory>(std::move(points), "zig-zag through the cage"));
  };
  config.expected_s = 13.5;
  ExperimentWorld world(std::move(config));
  double min_target = std::numeric_limits<double>::infinity();
  world.runUntil(13.5, [&](const WorldSample& s) {
    if (s.operator_known) min_target = std::min(min_target, world.cageDistanceOf(s.x_cmd));
    return false;
  });

  ConstraintResult r;
  r.mode = mode;
  r.min_distance_m = std::numeric_limits<double>::infinity();
  r.min_target_distance_m = min_target;
  for (const WorldSample& s : world.samples()) {
    r.t.push_back(s.t);
    r.distance.push_back(s.cage_distance);
    r.x_cmd.push_back(s.x_cmd);
    r.ee.push_back(s.ee_true);
    r.min_distance_m = std::min(r.min_distance_m, s.cage_distance);
    if (s.cage_distance < 0) ++r.samples_inside;
  }
  r.samples = world.samples().size();
  return r;
}

}  // namespace tether
