#include "experiments/twist_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "experiments/contact_tasks.hpp"
#include "protocol/random.hpp"

namespace tether {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The twist starts this long after the hand reached its push goal and turns the handle steadily
// for kTwistS; the window is the steady twist once the contact's friction has settled.
constexpr double kTwistStart = 0.5;
constexpr double kTwistS = 2.0;
constexpr double kWindowStart = kTwistStart + 0.5;  // after the push goal
constexpr double kWindowLength = 1.5;
constexpr double kTwistRate = 0.3;  // rad/s about F_h's z, the seeds vary it +-20 %
// The tip's grip on the face (Bullet multiplies it with the link's 1.0): a rubber tip on wood.
constexpr double kBlockFriction = 1.0;
// The MPC's pull toward the orientation target (robot.yaml's 5 is a soft preference: the tool
// would turn with the handle only slowly; at 50 and more the twisting loop loses the contact at
// 25 ms one way), the torque's scaling to the wrist (at 1.0 likewise) and its deadband (a wrist's
// torque resolution: operator.yaml's 2 mN m would hide a fifth of these 20-60 mN m).
constexpr double kOrientationWeight = 25.0;
constexpr double kTorqueScale = 0.5;
constexpr double kTorqueDeadband = 0.0005;  // device N m
// The handle's wrist: a stylus's rotational inertia with the fingers on it.
constexpr double kWristInertia = 2e-4;       // kg m^2
constexpr double kWristDamping = 0.005;      // N m s/rad, the device's own
constexpr double kWristMaxTorque = 0.5;      // N m
constexpr double kTorqueGrowthFloor = 0.01;  // N m: smaller oscillations are not growth

/// A JSON number (null when not finite).
std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "null";
}

double meanOf(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

void judgeTwist(TwistTrial& trial) {
  judgeContact(trial.force);
  trial.unstable = trial.force.unstable;
  trial.why = trial.force.why;
  const WindowSpread spread =
      windowSpread(trial.t, trial.torque_nm, trial.window_begin, trial.window_end);
  trial.torque_std_nm = standardDeviation(spread.values);
  const double first = spread.first, last = spread.last;
  trial.torque_growth = spread.growth;
  if (!trial.unstable && last > 1.5 * first && last > kTorqueGrowthFloor) {
    trial.unstable = true;
    trial.why = "torque oscillation grows";
  }
}

TwistTrial runTwistTrial(const ExperimentOptions& options, ControllerMode mode,
                         std::uint64_t seed) {
  WorldConfig config = baseWorld(options, mode);
  // The orientation target: the MPC's orientation block, the handle's wrist.
  config.server.teleop.arm.task.augment.orientation = true;
  config.server.teleop.legged.task.augment.orientation = true;
  config.server.teleop.legged.task.ee_orientation_weight = kOrientationWeight;
  // The weight while the operator sends an orientation (robot.yaml's 300 for free motion): the
  // same, so the twist sees one orientation weight however the target arrives.
  config.server.teleop.legged.task.augment.orientation_target_weight = kOrientationWeight;
  config.server.teleop.arm.task.augment.orientation_target_weight = kOrientationWeight;
  // And one position weight (robot.yaml's ee_position_target_weight stiffens the position against
  // a 300 orientation's pull in free motion; against this soft one the contact's torque is the
  // point: stiffened, the arm holds the twist back to 0.013 N m).
  config.server.teleop.legged.task.ee_position_target_weight.setZero();
  config.server.teleop.arm.task.ee_position_target_weight.setZero();
  config.op.loop.torque_rendering.scale = kTorqueScale;
  config.op.loop.torque_rendering.deadband_n = kTorqueDeadband;
  config.orientation_target = true;
  SimDeviceParameters& device = config.op.sim_device;
  device.rotation_inertia_kg_m2 = kWristInertia;
  device.rotation_damping_nms_per_rad = kWristDamping;
  device.specs.renders_torque = true;
  device.specs.max_torque_nm = kWristMaxTorque;
  // The block as in the contact trials, seeded alike (the same gap, speed, push and grip).
  Random rng(seed, 7);
  const ContactScene scene;
  const double gap = scene.gap_m + 0.02 * (rng.uniform() - 0.5);
  const Eigen::Vector3d ee0 = nominalEndEffector(config.sim);
  placeBlock(config, scene, ee0.x() + gap);
  config.sim.block.friction = kBlockFriction;
  const auto [push, hand] = seededPush(options, config, rng, seed);
  TwistParameters twist;
  twist.rate_rad_s = kTwistRate * (0.8 + 0.4 * rng.uniform());
  twist.axis = Eigen::Vector3d::UnitZ();  // a yaw of the handle
  twist.duration_s = kTwistS;
  auto geometry = std::make_shared<ContactTaskGeometry>();
  geometry->direction = push.direction.normalized();
  geometry->lateral = Eigen::Vector3d::UnitZ().cross(geometry->direction).normalized();
  geometry->speed_m_s = push.approach_speed_m_s;
  geometry->release = false;
  const double scale = config.op.loop.coupling.scale;
  const Eigen::Matrix3d R_rh = config.op.loop.coupling.device_to_robot;
  const double face_x = config.sim.block.position_world.x() - 0.5 * scene.size.x();
  config.human_factory = [=](const ExperimentWorld& w) {
    ContactTaskGeometry& g = *geometry;
    placeOnFace(g, w, face_x, scale, R_rh, push, hand);
    auto human = std::make_shared<HumanOperatorModel>(
        hand, std::make_unique<SampledTrajectory>(contactTaskPoints(ContactTask::kSteadyPush, g),
                                                  "twist"));
    TwistParameters t = twist;
    t.start_s = g.goal_m / g.speed_m_s + kTwistStart;
    human->setTwist(t);
    return human;
  };
  config.expected_s = 8.0;
  ExperimentWorld world(std::move(config));

  TwistTrial trial;
  trial.seed = seed;
  trial.twist_rate_rad_s = twist.rate_rad_s;
  const double t_goal = geometry->goal_m / geometry->speed_m_s;
  trial.window_begin = t_goal + kWindowStart;
  trial.window_end = trial.window_begin + kWindowLength;
  double t_contact = -1.0;
  world.runUntil(trial.window_end + 0.01, [&](const WorldSample& s) {
    if (t_contact < 0 && s.tool_contact) t_contact = s.t;
    return s.t >= trial.window_end;
  });
  trial.contact = t_contact >= 0 && t_contact < trial.window_begin;
  trial.t_contact = t_contact;
  ContactTrial& f = trial.force;
  f.seed = seed;
  f.contact = trial.contact;
  f.t_contact = t_contact;
  f.task = ContactTask::kSteadyPush;
  f.window_begin = trial.window_begin;
  f.window_end = trial.window_end;
  if (!trial.contact) {
    judgeTwist(trial);
    return trial;
  }
  // The rendered torque of sample i answers the measured one a feedback delay earlier.
  const double tick_s = nsToSeconds(world.server().tickPeriod());
  const auto lag = static_cast<std::ptrdiff_t>(
      std::llround(nsToSeconds(options.impairment.down.delay) / tick_s));
  const std::vector<WorldSample>& samples = world.samples();
  std::vector<double> measured, rendered;
  int apart = 0;
  bool left_running = false;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const WorldSample& s = samples[i];
    if (s.t < t_contact - 0.2) continue;
    if (s.t > trial.window_end) break;
    trial.t.push_back(s.t);
    trial.torque_nm.push_back(s.torque.norm());
    trial.rendered_nm.push_back(s.torque_rendered_world.norm());
    f.t.push_back(s.t);
    f.force_n.push_back(s.force.norm());
    f.rendered_n.push_back(s.force_rendered_world.norm());
    if (s.t >= t_contact) f.peak_force_n = std::max(f.peak_force_n, s.force.norm());
    if (s.t >= t_contact && s.mode != ServerMode::kRunning) left_running = true;
    if (s.t < trial.window_begin) continue;
    apart = s.tool_contact ? 0 : apart + 1;
    if (apart == 4) ++f.contact_losses;  // a separation of 10 ms (4 ticks at 400 Hz)
    const auto j = static_cast<std::ptrdiff_t>(i) - lag;
    if (j < 0) continue;
    measured.push_back(samples[static_cast<std::size_t>(j)].torque.norm());
    rendered.push_back(s.torque_rendered_world.norm());
  }
  trial.measured_torque_nm = meanOf(measured);
  trial.rendered_torque_nm = meanOf(rendered);
  trial.rendered_over_measured =
      trial.measured_torque_nm > 0 ? trial.rendered_torque_nm / trial.measured_torque_nm : kNaN;
  f.holds = world.holdsSinceStart();
  judgeTwist(trial);
  if (left_running && !trial.unstable) {
    trial.unstable = true;
    trial.why = "server left running";
  }
  return trial;
}

TwistResult runTwist(const ExperimentOptions& options, ControllerMode mode) {
  TwistResult r;
  r.mode = mode;
  r.one_way_delay_s = nsToSeconds(options.impairment.up.delay);
  r.worst_rendered_over_measured = kNaN;
  double ratio = 0.0, torque = 0.0;
  int scored = 0;
  for (int k = 0; k < options.contact_trials; ++k) {
    r.trials.push_back(runTwistTrial(options, mode, options.seed + static_cast<std::uint64_t>(k)));
    const TwistTrial& t = r.trials.back();
    r.unstable_trials += t.unstable ? 1 : 0;
    if (!std::isfinite(t.rendered_over_measured)) continue;
    if (scored == 0 ||
        std::abs(t.rendered_over_measured - 1.0) > std::abs(r.worst_rendered_over_measured - 1.0))
      r.worst_rendered_over_measured = t.rendered_over_measured;
    ratio += t.rendered_over_measured;
    torque += t.measured_torque_nm;
    ++scored;
  }
  r.mean_rendered_over_measured = scored > 0 ? ratio / scored : kNaN;
  r.mean_measured_torque_nm = scored > 0 ? torque / scored : kNaN;
  return r;
}

std::string twistTableMarkdown(const std::vector<TwistResult>& results) {
  std::string s =
      "| mode | one-way delay | unstable | measured torque (N m) | rendered / measured (mean) | "
      "worst trial |\n|---|---|---|---|---|---|\n";
  for (const TwistResult& r : results) {
    s += fmt::format("| {} | {:.0f} ms | {}/{} | {:.3f} | {:.3f} | {:.3f} |\n",
                     controllerModeName(r.mode), 1e3 * r.one_way_delay_s, r.unstable_trials,
                     r.trials.size(), r.mean_measured_torque_nm, r.mean_rendered_over_measured,
                     r.worst_rendered_over_measured);
  }
  return s;
}

std::string twistJson(const std::vector<TwistResult>& results) {
  std::string s = "[\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const TwistResult& r = results[k];
    s += fmt::format(
        "  {{\"mode\": \"{}\", \"one_way_delay_s\": {}, \"unstable_trials\": {}, "
        "\"mean_measured_torque_nm\": {}, \"mean_rendered_over_measured\": {}, "
        "\"worst_rendered_over_measured\": {}, \"trials\": [",
        controllerModeName(r.mode), r.one_way_delay_s, r.unstable_trials,
        num(r.mean_measured_torque_nm), num(r.mean_rendered_over_measured),
        num(r.worst_rendered_over_measured));
    for (std::size_t i = 0; i < r.trials.size(); ++i) {
      const TwistTrial& t = r.trials[i];
      s += fmt::format(
          "{}{{\"seed\": {}, \"twist_rate_rad_s\": {}, \"measured_torque_nm\": {}, "
          "\"rendered_torque_nm\": {}, \"rendered_over_measured\": {}, \"torque_std_nm\": {}, "
          "\"mean_force_n\": {}, \"unstable\": {}, \"why\": \"{}\"}}",
          i ? ", " : "", t.seed, t.twist_rate_rad_s, num(t.measured_torque_nm),
          num(t.rendered_torque_nm), num(t.rendered_over_measured), num(t.torque_std_nm),
          num(t.force.mean_force_n), t.unstable ? "true" : "false", t.why);
    }
    s += k + 1 < results.size() ? "]},\n" : "]}\n";
  }
  return s + "]\n";
}

}  // namespace tether
