#include "experiments/walk_and_push.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "experiments/contact_tasks.hpp"
#include "experiments/fetch.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "protocol/random.hpp"

namespace tether {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxStroke = 0.1;       // m of hand per clutch stroke, at most
constexpr double kGap = 0.08;            // m, the face beyond the target the strokes leave (+-1 cm)
constexpr double kArrivedWithin = 0.02;  // m, |ee - x_d| standing, for kArrivedFor
constexpr double kArrivedFor = 0.5;      // s
constexpr double kArrivalTimeout = 8.0;  // s after the last stroke: push anyway, not arrived
constexpr double kRecordEvery = 0.1;     // s, the base's path

/// The hand's strokes to the block, then (once the robot stands there) the push: the contact
/// task's points, placed from where the robot stands when it is known, and started then.
class StrokesThenPush final : public IntendedTrajectory {
 public:
  explicit StrokesThenPush(std::vector<SampledTrajectory::Point> strokes)
      : strokes_(std::move(strokes), "walk and push: clutch strokes") {}
  IntendedSample sample(double t) const override {
    return push_ && t >= push_start_ ? push_->sample(t) : strokes_.sample(t);
  }
  double duration() const override {
    return push_ ? push_->duration() : std::numeric_limits<double>::infinity();
  }
  std::string describe() const override { return "walk and push"; }
  /// The push's points (from the hand's rest at the end of the strokes, t from 0) from start_s.
  void startPush(double start_s, std::vector<SampledTrajectory::Point> points) {
    const Eigen::Vector3d rest = strokes_.points().back().position;
    for (SampledTrajectory::Point& p : points) {
      p.t += start_s;
      p.position += rest;
    }
    push_start_ = start_s;
    push_.emplace(std::move(points), "walk and push: steady push");
  }
  bool pushing() const { return push_.has_value(); }
  double strokesEnd() const { return strokes_.points().back().t; }

 private:
  SampledTrajectory strokes_;
  std::optional<SampledTrajectory> push_;
  double push_start_ = 0.0;
};

double quantileOr(const std::vector<double>& v, double q) {
  return v.empty() ? kNaN : quantile(v, q);
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null";
}

}  // namespace

WalkAndPushTrial runWalkAndPushTrial(const ExperimentOptions& options, ControllerMode mode,
                                     std::uint64_t seed, double walk_m) {
  WorldConfig config = baseWorld(options, mode);
  enableWalking(config);
  // The contact trials' seeded variations: the gap, the push's speed and force, the hand.
  Random rng(seed, 7);
  const double gap = kGap + 0.02 * (rng.uniform() - 0.5);
  const auto [push, hand] = seededPush(options, config, rng, seed);

  const ContactScene scene;
  const Eigen::Vector3d ee0 = nominalEndEffector(config.sim);
  const double face_x = ee0.x() + walk_m + gap;
  placeBlock(config, scene, face_x);

  // Strokes of at most kMaxStroke of hand, as many as carry the target walk_m towards the face.
  const double scale = config.op.loop.coupling.scale;
  const Eigen::Matrix3d R_rh = config.op.loop.coupling.device_to_robot;
  const Eigen::Vector3d direction = push.direction.normalized();
  const int strokes = static_cast<int>(std::ceil(walk_m / (scale * kMaxStroke) - 1e-9));
  const double stroke_m = walk_m / (strokes * scale);
  auto trajectory = std::make_unique<StrokesThenPush>(
      indexingStrokePoints(direction, strokes, stroke_m, false, kArrivedFor));
  StrokesThenPush* hand_plan = trajectory.get();
  config.human = std::make_shared<HumanOperatorModel>(hand, std::move(trajectory));
  const double strokes_end = hand_plan->strokesEnd() - kArrivedFor;
  config.expected_s = strokes_end + 8.0;
  ExperimentWorld world(std::move(config));

  const BaseFollower* follower = world.server().follower();
  const Eigen::Vector3d base0 = world.simWorld().state().base_pose_world.translation;
  const std::uint64_t calls0 = world.server().mpc()->numCalls();
  const std::uint64_t failures0 = world.server().mpc()->numFailures();
  WalkGroundTruth watch(world.simWorld());
  WalkAndPushTrial r;
  r.seed = seed;
  ContactTrial& trial = r.contact;
  trial.seed = seed;
  trial.task = ContactTask::kSteadyPush;
  ContactTaskGeometry geometry;
  geometry.direction = direction;
  geometry.lateral = Eigen::Vector3d::UnitZ().cross(direction).normalized();
  geometry.speed_m_s = push.approach_speed_m_s;
  geometry.release = false;
  std::vector<double> walking, standing;
  double still_since = kNaN, next_record = 0.0, t_contact = -1.0, window_end = 0.0;
  std::vector<std::pair<double, Eigen::Vector3d>> track;
  const double max_s = strokes_end + kArrivalTimeout + 10.0;
  const bool done = world.runUntil(max_s, [&](const WorldSample& s) {
    watch.tick();
    const Eigen::Vector3d b = world.simWorld().state().base_pose_world.translation;
    const double error = (s.ee_true - s.x_cmd).norm();
    const bool stepping = follower && follower->walking();
    if (s.operator_known && s.t > 0.5 && !hand_plan->pushing()) {
      (stepping ? walking : standing).push_back(error);
    }
    r.walked_m = std::max(r.walked_m, (b - base0).head<2>().norm());
    if (s.t >= next_record) {
      next_record += kRecordEvery;
      r.base_path.emplace_back(s.t, b.x(), b.y());
      track.emplace_back(s.t, b);
      if (track.size() > 3) {
        const auto& old = track[track.size() - 4];
        r.base_speed_m_s =
            std::max(r.base_speed_m_s, (b - old.second).head<2>().norm() / (s.t - old.first));
      }
    }
    if (!hand_plan->pushing() && s.t > strokes_end) {
      const bool still = !stepping && error < kArrivedWithin;
      if (!still) {
        still_since = kNaN;
      } else if (std::isnan(still_since)) {
        still_since = s.t;
      }
      const bool arrived = still && s.t - still_since >= kArrivedFor;
      if (arrived || s.t > strokes_end + kArrivalTimeout) {
        r.arrived = arrived;
        r.arrived_s = s.t;
        // The face as the hand sees it from where the robot stands now.
        placeOnFace(geometry, world, face_x, scale, R_rh, push, hand);
        hand_plan->startPush(s.t, contactTaskPoints(ContactTask::kSteadyPush, geometry));
      }
    }
    if (t_contact < 0 && s.tool_contact) {
      t_contact = s.t;
      window_end = contactTaskWindow(ContactTask::kSteadyPush, geometry, t_contact).second;
    }
    return t_contact >= 0 && s.t >= window_end;
  });
  r.walking_median_m = quantileOr(walking, 0.5);
  r.walking_p90_m = quantileOr(walking, 0.9);
  r.standing_median_m = quantileOr(standing, 0.5);
  r.standing_p90_m = quantileOr(standing, 0.9);
  r.max_slip_m = watch.max_slip;
  r.fell = watch.fell(base0.z());
  r.mpc_calls = world.server().mpc()->numCalls() - calls0;
  r.mpc_failures = world.server().mpc()->numFailures() - failures0;
  r.mpc_rate_hz = static_cast<double>(r.mpc_calls) / world.now();
  trial.contact = done;
  trial.t_contact = t_contact;
  trial.holds = world.holdsSinceStart();
  if (!trial.contact) {
    judgeContact(trial);
    return r;
  }
  std::tie(trial.window_begin, trial.window_end) =
      contactTaskWindow(ContactTask::kSteadyPush, geometry, t_contact);
  scoreContactWindow(world, options, trial);
  return r;
}

WalkAndPushResult runWalkAndPush(const ExperimentOptions& options, ControllerMode mode,
                                 double walk_m) {
  WalkAndPushResult r;
  r.mode = mode;
  r.one_way_delay_s = nsToSeconds(options.impairment.up.delay);
  std::vector<double> walking, standing;
  double felt = 0.0, force = 0.0, rate = 0.0;
  int felt_n = 0;
  for (int k = 0; k < options.contact_trials; ++k) {
    r.trials.push_back(
        runWalkAndPushTrial(options, mode, options.seed + static_cast<std::uint64_t>(k), walk_m));
    const WalkAndPushTrial& t = r.trials.back();
    r.unstable_trials += t.contact.unstable ? 1 : 0;
    r.falls += t.fell ? 1 : 0;
    r.arrivals += t.arrived ? 1 : 0;
    r.max_slip_m = std::max(r.max_slip_m, t.max_slip_m);
    rate += t.mpc_rate_hz;
    if (std::isfinite(t.contact.rendered_over_measured)) {
      felt += t.contact.rendered_over_measured;
      force += t.contact.mean_force_n;
      ++felt_n;
    }
  }
  // The pooled quantiles would need every sample; the trials' medians and p90s are close in
  // length, so their means stand for them.
  const auto mean = [&](double WalkAndPushTrial::*field) {
    double sum = 0.0;
    int n = 0;
    for (const WalkAndPushTrial& t : r.trials) {
      if (!std::isfinite(t.*field)) continue;
      sum += t.*field;
      ++n;
    }
    return n > 0 ? sum / n : kNaN;
  };
  r.walking_median_m = mean(&WalkAndPushTrial::walking_median_m);
  r.walking_p90_m = mean(&WalkAndPushTrial::walking_p90_m);
  r.standing_median_m = mean(&WalkAndPushTrial::standing_median_m);
  r.standing_p90_m = mean(&WalkAndPushTrial::standing_p90_m);
  r.mean_rendered_over_measured = felt_n > 0 ? felt / felt_n : kNaN;
  r.mean_force_n = felt_n > 0 ? force / felt_n : kNaN;
  r.mpc_rate_hz = r.trials.empty() ? 0.0 : rate / static_cast<double>(r.trials.size());
  return r;
}

std::string walkAndPushTable(const std::vector<WalkAndPushResult>& results) {
  std::string s =
      "| mode | one-way delay | unstable | falls | arrived | walking med / p90 (m) | standing med "
      "/ p90 (m) | slip (m) | force (N) | rendered / measured | MPC rate |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const WalkAndPushResult& r : results) {
    s += fmt::format(
        "| {} | {:.0f} ms | {}/{} | {} | {} | {:.4f} / {:.4f} | {:.4f} / {:.4f} | {:.4f} | {:.1f} "
        "| {:.3f} | {:.1f} Hz |\n",
        controllerModeName(r.mode), 1e3 * r.one_way_delay_s, r.unstable_trials, r.trials.size(),
        r.falls, r.arrivals, r.walking_median_m, r.walking_p90_m, r.standing_median_m,
        r.standing_p90_m, r.max_slip_m, r.mean_force_n, r.mean_rendered_over_measured,
        r.mpc_rate_hz);
  }
  s += "walking: |ee - x_d| while the gait runs, standing: while every foot is down before the "
       "push (means of the trials' medians and p90s); slip: the largest stance foot's; force: the "
       "push's measured mean; MPC rate: solves per simulated second\n";
  return s;
}

std::string walkAndPushJson(const std::vector<WalkAndPushResult>& results) {
  std::string s = "[\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const WalkAndPushResult& r = results[k];
    s += fmt::format(
        "  {{\"mode\": \"{}\", \"one_way_delay_s\": {}, \"unstable_trials\": {}, \"falls\": {}, "
        "\"arrivals\": {}, \"walking_median_m\": {}, \"walking_p90_m\": {}, "
        "\"standing_median_m\": {}, \"standing_p90_m\": {}, \"max_slip_m\": {}, "
        "\"mean_force_n\": {}, \"mean_rendered_over_measured\": {}, \"mpc_rate_hz\": {}, "
        "\"trials\": [\n",
        controllerModeName(r.mode), num(r.one_way_delay_s), r.unstable_trials, r.falls, r.arrivals,
        num(r.walking_median_m), num(r.walking_p90_m), num(r.standing_median_m),
        num(r.standing_p90_m), num(r.max_slip_m), num(r.mean_force_n),
        num(r.mean_rendered_over_measured), num(r.mpc_rate_hz));
    for (std::size_t i = 0; i < r.trials.size(); ++i) {
      const WalkAndPushTrial& t = r.trials[i];
      const ContactTrial& c = t.contact;
      s += fmt::format(
          "    {{\"seed\": {}, \"unstable\": {}, \"why\": \"{}\", \"t_contact\": {}, "
          "\"force_std_n\": {}, \"peak_force_n\": {}, \"mean_force_n\": {}, "
          "\"rendered_over_measured\": {}, \"transparency\": {}, \"arrived\": {}, "
          "\"arrived_s\": {}, \"walking_median_m\": {}, \"walking_p90_m\": {}, "
          "\"standing_median_m\": {}, \"standing_p90_m\": {}, \"walked_m\": {}, "
          "\"base_speed_m_s\": {}, \"fell\": {}, \"max_slip_m\": {}, \"mpc_calls\": {}, "
          "\"mpc_failures\": {}, \"mpc_rate_hz\": {}, \"base_path\": [",
          t.seed, c.unstable, c.why, num(c.t_contact), num(c.force_std_n), num(c.peak_force_n),
          num(c.mean_force_n), num(c.rendered_over_measured), num(c.transparency), t.arrived,
          num(t.arrived_s), num(t.walking_median_m), num(t.walking_p90_m), num(t.standing_median_m),
          num(t.standing_p90_m), num(t.walked_m), num(t.base_speed_m_s), t.fell, num(t.max_slip_m),
          t.mpc_calls, t.mpc_failures, num(t.mpc_rate_hz));
      for (std::size_t j = 0; j < t.base_path.size(); ++j) {
        const Eigen::Vector3d& p = t.base_path[j];
        s += fmt::format("{}[{}, {}, {}]", j ? ", " : "", num(p.x()), num(p.y()), num(p.z()));
      }
      s += i + 1 < r.trials.size() ? "]},\n" : "]}\n";
    }
    s += k + 1 < results.size() ? "  ]},\n" : "  ]}\n";
  }
  return s + "]\n";
}

}  // namespace tether
