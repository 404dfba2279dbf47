#include "experiments/fetch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

#include "operator_station/human/intended_trajectory.hpp"

namespace tether {
namespace {

constexpr double kStroke = 0.1;       // m of hand per clutch stroke (x 3 coupling: 0.3 m of target)
constexpr double kStrokeS = 0.8;      // s, the hand's stroke with the clutch held
constexpr double kDwellS = 0.2;       // s, the hand still at each end of a stroke
constexpr double kReturnS = 0.4;      // s, its way back with the clutch released
constexpr double kFar = 1.5;          // m of target ahead
constexpr double kHoldFarS = 4.0;     // s at the far point
constexpr double kSettleEndS = 6.0;   // s after the last stroke
constexpr double kBackWithin = 0.03;  // m
constexpr double kRecordEvery = 0.01;  // s
// The rate band: the hand's intended excursion (F_h; the device's workspace is 7.5 cm, the band
// from 5.6 cm, the hand's spring against the band's holds it at the edge: the base at full
// speed), how long it moves there and holds it ahead and behind (2 m each way at 0.3 m/s).
constexpr double kBandExcursion = 0.085;  // m
constexpr double kBandMoveS = 0.5;        // s, from the centre to the edge and back
constexpr double kBandCrossS = 0.8;       // s, from the edge ahead to the edge behind
constexpr double kBandOutS = 6.4;         // s held ahead
constexpr double kBandBackS = 6.4;        // s held behind

double quantileOr(std::vector<double> v, double q) {
  return v.empty() ? std::nan("") : quantile(std::move(v), q);
}

}  // namespace

std::vector<SampledTrajectory::Point> indexingStrokePoints(const Eigen::Vector3d& direction,
                                                           int strokes, double stroke_m,
                                                           bool and_back, double end_hold_s) {
  std::vector<SampledTrajectory::Point> p;
  double t = 0.0;
  const Eigen::Vector3d half = 0.5 * stroke_m * direction;  // within the device's workspace
  p.push_back({t, Eigen::Vector3d::Zero(), false});
  for (int pass = 0; pass < (and_back ? 2 : 1); ++pass) {
    const Eigen::Vector3d from = pass == 0 ? Eigen::Vector3d(-half) : half;
    const Eigen::Vector3d to = -from;
    t += 0.5;
    p.push_back({t, from, false});
    for (int k = 0; k < strokes; ++k) {
      p.push_back({t + 1e-3, from, true});
      t += kStrokeS;
      p.push_back({t, to, true});
      t += kDwellS;
      p.push_back({t, to, true});
      p.push_back({t + 1e-3, to, false});
      t += kReturnS;
      p.push_back({t, from, false});
      t += kDwellS;
      p.push_back({t, from, false});
    }
    t += pass == 0 && and_back ? kHoldFarS : end_hold_s;
    p.push_back({t, from, false});
  }
  return p;
}

namespace {

/// The fetch's strokes of kStroke, ending kSettleEndS after the last.
std::unique_ptr<SampledTrajectory> indexingStrokes(const Eigen::Vector3d& direction, int strokes,
                                                   bool and_back, double* duration) {
  std::vector<SampledTrajectory::Point> p =
      indexingStrokePoints(direction, strokes, kStroke, and_back, kSettleEndS);
  *duration = p.back().t;
  return std::make_unique<SampledTrajectory>(std::move(p), "fetch: clutch strokes");
}

/// The rate band's drive (walk.rate_band): the clutch held throughout, the hand pushes into the
/// band ahead for kBandOutS (the base driven at up to its speed), crosses to the band behind,
/// holds it kBandBackS and comes back to the centre. Ends kSettleEndS after.
std::unique_ptr<SampledTrajectory> rateBandDrive(const Eigen::Vector3d& direction,
                                                 double* far_hold_end, double* duration) {
  const Eigen::Vector3d edge = kBandExcursion * direction;
  std::vector<SampledTrajectory::Point> p;
  double t = 0.5;
  p.push_back({0.0, Eigen::Vector3d::Zero(), true});
  p.push_back({t, Eigen::Vector3d::Zero(), true});
  t += kBandMoveS;
  p.push_back({t, edge, true});
  t += kBandOutS;
  p.push_back({t, edge, true});
  *far_hold_end = t;
  t += kBandCrossS;
  p.push_back({t, -edge, true});
  t += kBandBackS;
  p.push_back({t, -edge, true});
  t += kBandMoveS;
  p.push_back({t, Eigen::Vector3d::Zero(), true});
  t += kSettleEndS;
  p.push_back({t, Eigen::Vector3d::Zero(), true});
  *duration = t;
  return std::make_unique<SampledTrajectory>(std::move(p), "fetch: the rate band");
}

}  // namespace

const char* toString(FetchDrive drive) {
  return drive == FetchDrive::kRateBand ? "rate_band" : "clutch";
}

WalkGroundTruth::WalkGroundTruth(const SimWorld& w)
    : world(w), was_contact(w.settings().foot_links.size(), true) {
  for (const std::string& foot : w.settings().foot_links) {
    touchdown.push_back(w.linkPose(foot).translation);
  }
}

void WalkGroundTruth::tick() {
  const SimState& state = world.state();
  const Transform& base = state.base_pose_world;
  min_height = std::min(min_height, base.translation.z());
  max_tilt = std::max(max_tilt, std::acos(std::clamp(base.rotation(2, 2), -1.0, 1.0)));
  const std::vector<std::string>& feet = world.settings().foot_links;
  for (std::size_t k = 0; k < feet.size() && k < state.feet.size(); ++k) {
    const Eigen::Vector3d p = world.linkPose(feet[k]).translation;
    const bool contact = state.feet[k].in_contact;
    if (contact && !was_contact[k]) touchdown[k] = p;
    if (contact) max_slip = std::max(max_slip, (p - touchdown[k]).head<2>().norm());
    was_contact[k] = contact;
  }
}

bool WalkGroundTruth::fell(double standing_height_m) const {
  return !(min_height > 0.8 * standing_height_m) || !(max_tilt < 0.5);
}

void enableWalking(WorldConfig& config) {
  config.server.walk.enabled = true;
  config.op.loop.walk = true;
  config.op.loop.coupling.target_min_robot = Eigen::Vector3d(-2.5, -2.5, 0.0);
  config.op.loop.coupling.target_max_robot = Eigen::Vector3d(2.5, 2.5, 1.5);
}

/// The experiments' world, walking or not, without the block.
static WorldConfig walkWorld(const ExperimentOptions& options, ControllerMode mode, bool walk) {
  const BaseSettings base = loadBaseSettings(options);
  WorldConfig config;
  config.server = base.server;
  config.server.teleop.mpc.mode = mode;
  config.server.walk.enabled = walk;
  config.sim = base.sim;
  config.sim.block_enabled = false;  // the contact experiments' block stands in the way
  config.op = base.op;
  config.op.loop.walk = walk;
  if (walk) enableWalking(config);
  config.impairment = options.impairment;
  return config;
}

FetchResult runFetch(const ExperimentOptions& options, ControllerMode mode, bool walk,
                     FetchDrive drive) {
  WorldConfig config = walkWorld(options, mode, walk);
  const double scale = config.op.loop.coupling.scale;
  const int strokes = static_cast<int>(std::ceil(kFar / (scale * kStroke) - 1e-9));
  double duration = 0.0;
  double far_hold_end = 1.0 + strokes * (kStrokeS + kReturnS + 2 * kDwellS) + kHoldFarS;
  if (drive == FetchDrive::kRateBand) {
    config.op.loop.rate_band.enabled = true;
    config.human = std::make_shared<HumanOperatorModel>(
        config.op.hand, rateBandDrive(Eigen::Vector3d::UnitX(), &far_hold_end, &duration));
  } else {
    config.human = std::make_shared<HumanOperatorModel>(
        config.op.hand, indexingStrokes(Eigen::Vector3d::UnitX(), strokes, true, &duration));
  }
  config.expected_s = duration;
  ExperimentWorld world(std::move(config));
  const BaseFollower* follower = world.server().follower();
  const Eigen::Vector3d start_ee = world.simWorld().linkPose("ee").translation;
  const Eigen::Vector3d base0 = world.simWorld().state().base_pose_world.translation;
  const Eigen::Vector3d far = start_ee + strokes * scale * kStroke * Eigen::Vector3d::UnitX();
  const std::uint64_t calls0 = world.server().mpc()->numCalls();
  const std::uint64_t failures0 = world.server().mpc()->numFailures();
  WalkGroundTruth watch(world.simWorld());
  FetchResult r;
  r.mode = mode;
  r.walk = walk;
  r.drive = drive;
  std::vector<double> walking, standing;
  double next_record = 0.0, back_since = std::nan("");
  std::vector<std::pair<double, Eigen::Vector3d>> base_track;
  world.runUntil(duration, [&](const WorldSample& s) {
    watch.tick();
    const Eigen::Vector3d b = world.simWorld().state().base_pose_world.translation;
    const double error = (s.ee_true - s.x_cmd).norm();
    const bool stepping = follower && follower->walking();
    if (s.operator_known && s.t > 0.5) (stepping ? walking : standing).push_back(error);
    r.base_travel_m = std::max(r.base_travel_m, (b - base0).head<2>().norm());
    if (s.t >= next_record) {
      next_record += kRecordEvery;
      r.t.push_back(s.t);
      r.base.push_back(b);
      r.x_cmd.push_back(s.x_cmd);
      r.ee.push_back(s.ee_true);
      base_track.emplace_back(s.t, b);
      if (base_track.size() > 25) {
        const auto& old = base_track[base_track.size() - 26];
        r.base_speed_m_s =
            std::max(r.base_speed_m_s, (b - old.second).head<2>().norm() / (s.t - old.first));
      }
    }
    r.target_reach_m = std::max(r.target_reach_m, (s.x_cmd - start_ee).head<2>().norm());
    if (s.t <= far_hold_end) {
      r.far_error_m =
          drive == FetchDrive::kRateBand ? (s.ee_true - s.x_cmd).norm() : (s.ee_true - far).norm();
    }
    const bool back =
        s.t > far_hold_end && !stepping && (s.ee_true - start_ee).norm() < kBackWithin;
    if (!back) {
      back_since = std::nan("");
    } else if (std::isnan(back_since)) {
      back_since = s.t;
    }
    r.back_error_m = (s.ee_true - start_ee).norm();
    r.back_target_m = (s.x_cmd - start_ee).norm();
    return false;
  });
  // From the first stroke (the hand takes 0.5 s to its start).
  r.back_at_s = std::isnan(back_since) ? std::nan("") : back_since - 0.5;
  r.walking_median_m = quantileOr(walking, 0.5);
  r.walking_p90_m = quantileOr(walking, 0.9);
  r.standing_median_m = quantileOr(standing, 0.5);
  r.standing_p90_m = quantileOr(standing, 0.9);
  r.walking_s = static_cast<double>(walking.size()) * nsToSeconds(world.server().tickPeriod());
  r.max_slip_m = watch.max_slip;
  r.min_height_m = watch.min_height;
  r.max_tilt_rad = watch.max_tilt;
  const double z0 = base0.z();
  r.fell = watch.fell(z0);
  r.walks = follower ? follower->walksStarted() : 0;
  r.mpc_calls = world.server().mpc()->numCalls() - calls0;
  r.mpc_failures = world.server().mpc()->numFailures() - failures0;
  r.mpc_rate_hz = static_cast<double>(r.mpc_calls) / duration;
  return r;
}

std::vector<WalkTrialResult> runWalkTrials(const ExperimentOptions& options, int trials) {
  std::vector<WalkTrialResult> out;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> bearing(-M_PI, M_PI), reach(0.5, 2.0);
  for (int i = 0; i < trials; ++i) {
    WalkTrialResult r;
    r.bearing_rad = bearing(rng);
    const double wanted = reach(rng);
    WorldConfig config = walkWorld(options, ControllerMode::kAugmented, true);
    const double per_stroke = config.op.loop.coupling.scale * kStroke;
    const int strokes = std::max(1, static_cast<int>(std::lround(wanted / per_stroke)));
    r.distance_m = strokes * per_stroke;
    double duration = 0.0;
    const Eigen::Vector3d direction(std::cos(r.bearing_rad), std::sin(r.bearing_rad), 0.0);
    config.human = std::make_shared<HumanOperatorModel>(
        config.op.hand, indexingStrokes(direction, strokes, false, &duration));
    config.expected_s = duration;
    ExperimentWorld world(std::move(config));
    const Eigen::Vector3d base0 = world.simWorld().state().base_pose_world.translation;
    WalkGroundTruth watch(world.simWorld());
    std::vector<double> walking;
    const BaseFollower* follower = world.server().follower();
    world.runUntil(duration, [&](const WorldSample& s) {
      watch.tick();
      if (follower->walking()) walking.push_back((s.ee_true - s.x_cmd).norm());
      r.end_error_m = (s.ee_true - s.x_cmd).norm();
      return false;
    });
    r.base_travel_m =
        (world.simWorld().state().base_pose_world.translation - base0).head<2>().norm();
    r.walking_median_m = quantileOr(walking, 0.5);
    r.walking_p90_m = quantileOr(walking, 0.9);
    r.max_slip_m = watch.max_slip;
    r.fell = watch.fell(base0.z());
    r.standing_at_end = !follower->walking();
    out.push_back(r);
    std::fprintf(stderr,
                 "walk trial %d: %.2f m at %+.2f rad: base moved %.2f m, end error %.4f m, walking "
                 "median %.4f m, slip %.4f m%s\n",
                 i + 1, r.distance_m, r.bearing_rad, r.base_travel_m, r.end_error_m,
                 r.walking_median_m, r.max_slip_m, r.fell ? ", FELL" : "");
  }
  return out;
}

std::string fetchTable(const std::vector<FetchResult>& runs) {
  std::string out = fmt::format(
      "{:<14} {:>5} | {:>17} | {:>17} | {:>6} {:>6} {:>6} | {:>6} {:>6} {:>6} | {:>5} {:>6} | "
      "{:>4} {:>7}\n",
      "fetch", "walk", "walking med/p90", "standing med/p90", "reach", "far", "back", "travel",
      "speed", "back@", "fell", "slip", "MPC", "rate");
  for (const FetchResult& r : runs) {
    out += fmt::format(
        "{:<14} {:>5} | {:>8.4f} {:>8.4f} | {:>8.4f} {:>8.4f} | {:>6.3f} {:>6.3f} {:>6.3f} | "
        "{:>6.3f} {:>6.3f} {:>6.2f} | {:>5} {:>6.4f} | {:>4} {:>5.1f}Hz\n",
        controllerModeName(r.mode),
        !r.walk                            ? "off"
        : r.drive == FetchDrive::kRateBand ? "band"
                                           : "on",
        r.walking_median_m, r.walking_p90_m, r.standing_median_m, r.standing_p90_m,
        r.target_reach_m, r.far_error_m, r.back_error_m, r.base_travel_m, r.base_speed_m_s,
        r.back_at_s, r.fell ? "yes" : "no", r.max_slip_m, r.mpc_calls, r.mpc_rate_hz);
  }
  out +=
      "walk on: clutch strokes, band: the rate band; errors in m: |ee - x_d| while the gait runs "
      "/ while every foot is down; reach: the target's farthest from the start; far: at the end "
      "of the hold 1.5 m ahead (band: as the hand leaves the band ahead); back: at the end; "
      "travel, speed (m, m/s): the base's farthest and "
      "fastest; back@: s from the first stroke until back within 3 cm, standing; slip: a stance "
      "foot's (m); MPC: solves and their rate\n";
  return out;
}

std::string writeFetch(const std::vector<FetchResult>& runs,
                       const std::vector<WalkTrialResult>& trials, const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string path = (std::filesystem::path(dir) / "fetch.json").string();
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write " + path);
  auto num = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null";
  };
  f << "{\"fetch\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const FetchResult& r = runs[i];
    f << fmt::format(
        "  {{\"mode\": \"{}\", \"walk\": {}, \"drive\": \"{}\", \"target_reach_m\": {}, "
        "\"back_target_m\": {}, \"walking_median_m\": {}, \"walking_p90_m\": {}, "
        "\"standing_median_m\": {}, \"standing_p90_m\": {}, \"walking_s\": {}, \"far_error_m\": "
        "{}, \"back_error_m\": {}, \"base_travel_m\": {}, \"base_speed_m_s\": {}, \"back_at_s\": "
        "{}, \"fell\": {}, \"min_height_m\": {}, \"max_tilt_rad\": {}, \"max_slip_m\": {}, "
        "\"walks\": {}, \"mpc_calls\": {}, \"mpc_failures\": {}, \"mpc_rate_hz\": {}, "
        "\"base_path\": [",
        controllerModeName(r.mode), r.walk, toString(r.drive), num(r.target_reach_m),
        num(r.back_target_m), num(r.walking_median_m), num(r.walking_p90_m),
        num(r.standing_median_m), num(r.standing_p90_m), num(r.walking_s), num(r.far_error_m),
        num(r.back_error_m), num(r.base_travel_m), num(r.base_speed_m_s), num(r.back_at_s), r.fell,
        num(r.min_height_m), num(r.max_tilt_rad), num(r.max_slip_m), r.walks, r.mpc_calls,
        r.mpc_failures, num(r.mpc_rate_hz));
    for (std::size_t k = 0; k < r.t.size(); k += 10) {  // 10 Hz
      f << fmt::format("{}[{}, {}, {}]", k ? ", " : "", num(r.t[k]), num(r.base[k].x()),
                       num(r.base[k].y()));
    }
    f << "]}" << (i + 1 < runs.size() ? ",\n" : "\n");
  }
  f << "], \"random_targets\": [\n";
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const WalkTrialResult& r = trials[i];
    f << fmt::format(
        "  {{\"bearing_rad\": {}, \"distance_m\": {}, \"base_travel_m\": {}, \"end_error_m\": "
        "{}, \"walking_median_m\": {}, \"walking_p90_m\": {}, \"max_slip_m\": {}, \"fell\": "
        "{}, \"standing_at_end\": {}}}{}\n",
        num(r.bearing_rad), num(r.distance_m), num(r.base_travel_m), num(r.end_error_m),
        num(r.walking_median_m), num(r.walking_p90_m), num(r.max_slip_m), r.fell, r.standing_at_end,
        i + 1 < trials.size() ? "," : "");
  }
  f << "]}\n";
  return path;
}

}  // namespace tether
