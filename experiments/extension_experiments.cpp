#include "experiments/extension_experiments.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "common/deploy_files.hpp"
#include "operator_station/human/intended_trajectory.hpp"

namespace tether {
namespace {

double rotationAngle(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle();
}

double maxOf(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

double meanOf(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << text;
}

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "null";
}

}  // namespace

OrientationResult runOrientation(const ExperimentOptions& options, ControllerMode mode,
                                 const OrientationMotion& motion) {
  WorldConfig config = baseWorld(options, mode);
  if (!motion.profile.empty()) {
    config.server.selectRobot(shippedRobotUrdf("quadruped_manipulator"),
                              projectFile(motion.profile));
    useRobotSetup(config.sim, *config.server.robot);
  }
  config.server.teleop.legged.task.augment.orientation = motion.augment_orientation;
  config.server.teleop.arm.task.augment.orientation = motion.augment_orientation;
  auto trajectory = std::make_unique<PoseReachSequence>(
      options.seed, motion.radius_m, motion.max_angle_rad, motion.move_s, motion.hold_s);
  const PoseReachSequence& poses = *trajectory;
  config.human = std::make_shared<HumanOperatorModel>(config.op.hand, std::move(trajectory));
  config.op.sim_device.wrist = motion.wrist;
  config.expected_s = options.warmup_s + motion.duration_s;
  ExperimentWorld world(std::move(config));
  world.run(options.warmup_s + motion.duration_s);

  OrientationResult r;
  r.mode = mode;
  r.wrist = motion.wrist;
  std::vector<double> angles, positions;
  for (const WorldSample& s : world.samples()) {
    if (s.t >= options.warmup_s && s.mode != ServerMode::kRunning) r.left_running = true;
    if (s.t < options.warmup_s || !s.operator_known) continue;
    if (s.has_orientation != motion.wrist) {
      throw std::runtime_error(motion.wrist ? "orientation: the operator sent no R_d"
                                            : "orientation: a device without a wrist sent R_d");
    }
    const double angle =
        motion.wrist ? rotationAngle(s.R_ee_true * s.R_cmd.transpose()) : std::nan("");
    const double position = (s.ee_true - s.x_cmd).norm();
    const bool moving = poses.moving(s.t);
    r.t.push_back(s.t);
    r.angle.push_back(angle);
    r.position.push_back(position);
    r.moving.push_back(moving);
    if (!moving) continue;
    if (motion.wrist) angles.push_back(angle);
    positions.push_back(position);
  }
  if (positions.empty()) throw std::runtime_error("orientation: no moving sample was scored");
  r.median_angle_rad = quantile(angles, 0.5);
  r.p90_angle_rad = quantile(angles, 0.9);
  r.max_angle_rad = angles.empty() ? std::nan("") : maxOf(angles);
  r.median_position_m = quantile(positions, 0.5);
  r.p90_position_m = quantile(positions, 0.9);
  return r;
}

ReversalResult runReversals(const ExperimentOptions& options, ControllerMode mode,
                            bool acceleration, const ReversalMotion& motion) {
  WorldConfig config = baseWorld(options, mode);
  config.server.teleop.legged.task.augment.acceleration = acceleration;
  config.server.teleop.arm.task.augment.acceleration = acceleration;
  config.op.loop.coupling.send_acceleration = acceleration;
  auto trajectory =
      std::make_unique<ReversingStrokes>(motion.amplitude_m, motion.speed_m_s, motion.reversal_s);
  const std::vector<double> turns = trajectory->reversalTimes(options.warmup_s + motion.duration_s);
  const double stroke_s = turns.size() > 1 ? turns[1] - turns[0] : motion.duration_s;
  config.human = std::make_shared<HumanOperatorModel>(config.op.hand, std::move(trajectory));
  config.expected_s = options.warmup_s + motion.duration_s;
  const Eigen::Matrix3d R_rh = config.op.loop.coupling.device_to_robot;
  ExperimentWorld world(std::move(config));
  world.run(options.warmup_s + motion.duration_s);
  // The stroke's axis in F_w: F_h's y through the coupling and the robot's yaw frame.
  const Eigen::Vector3d axis =
      world.haptic().robotYawFrame().rotation * (R_rh * Eigen::Vector3d::UnitY());

  ReversalResult r;
  r.mode = mode;
  r.acceleration = acceleration;
  std::vector<double> errors;
  for (const WorldSample& s : world.samples()) {
    if (s.t >= options.warmup_s && s.mode != ServerMode::kRunning) r.left_running = true;
    if (s.t < options.warmup_s || !s.operator_known) continue;
    r.t.push_back(s.t);
    r.error.push_back((s.ee_true - s.x_cmd).norm());
    r.stroke_cmd.push_back(axis.dot(s.x_cmd));
    r.stroke_ee.push_back(axis.dot(s.ee_true));
    errors.push_back(r.error.back());
  }
  if (errors.empty()) throw std::runtime_error("acceleration: no sample was scored");
  r.median_error_m = quantile(errors, 0.5);
  r.p90_error_m = quantile(errors, 0.9);
  // Each scored reversal: over the half strokes either side of its turn, the target's extreme and
  // the end effector's along the turn's side (+ for the turns at +amplitude).
  for (std::size_t k = 0; k < turns.size(); ++k) {
    const double t0 = turns[k] - 0.5 * stroke_s, t1 = turns[k] + 0.5 * stroke_s;
    if (t0 < options.warmup_s || t1 > options.warmup_s + motion.duration_s) continue;
    const double side = k % 2 == 0 ? 1.0 : -1.0;
    double cmd = -INFINITY, ee = -INFINITY;
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      if (r.t[i] < t0 || r.t[i] > t1) continue;
      cmd = std::max(cmd, side * r.stroke_cmd[i]);
      ee = std::max(ee, side * r.stroke_ee[i]);
    }
    r.overshoots.push_back(std::max(0.0, ee - cmd));
  }
  if (r.overshoots.empty()) throw std::runtime_error("acceleration: no reversal was scored");
  r.mean_overshoot_m = meanOf(r.overshoots);
  r.max_overshoot_m = maxOf(r.overshoots);
  return r;
}

std::vector<std::string> writeOrientationResults(const std::vector<OrientationResult>& results,
                                                 const OrientationMotion& motion,
                                                 const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  std::string json = fmt::format(
      "{{\n  \"motion\": {{\"radius_m\": {}, \"max_angle_rad\": {}, \"move_s\": {}, \"hold_s\": "
      "{}, \"duration_s\": {}, \"profile\": \"{}\"}},\n  \"orientation\": {{",
      num(motion.radius_m), num(motion.max_angle_rad), num(motion.move_s), num(motion.hold_s),
      num(motion.duration_s), motion.profile.empty() ? "shipped" : motion.profile);
  for (std::size_t k = 0; k < results.size(); ++k) {
    const OrientationResult& r = results[k];
    const std::string name =
        fmt::format("{}{}", controllerModeName(r.mode), r.wrist ? "" : "_position_only");
    json += fmt::format(
        "{}\n    \"{}\": {{\"median_angle_rad\": {}, \"p90_angle_rad\": {}, \"max_angle_rad\": {}, "
        "\"median_position_m\": {}, \"p90_position_m\": {}, \"left_running\": {}}}",
        k ? "," : "", name, num(r.median_angle_rad), num(r.p90_angle_rad), num(r.max_angle_rad),
        num(r.median_position_m), num(r.p90_position_m), r.left_running ? "true" : "false");
    std::string csv = "t,moving,angle_error_rad,position_error_m\n";
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      csv += fmt::format("{:.4f},{},{:.6g},{:.6g}\n", r.t[i], r.moving[i] ? 1 : 0, r.angle[i],
                         r.position[i]);
    }
    const auto path = std::filesystem::path(dir) / fmt::format("orientation_{}.csv", name);
    writeText(path, csv);
    files.push_back(path.string());
  }
  json += "\n  }\n}\n";
  const auto path = std::filesystem::path(dir) / "orientation.json";
  writeText(path, json);
  files.push_back(path.string());
  return files;
}

std::vector<std::string> writeReversalResults(const std::vector<ReversalResult>& results,
                                              const ReversalMotion& motion,
                                              const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  std::string json = fmt::format(
      "{{\n  \"motion\": {{\"amplitude_m\": {}, \"speed_m_s\": {}, \"reversal_s\": {}, "
      "\"duration_s\": {}}},\n  \"acceleration\": {{",
      num(motion.amplitude_m), num(motion.speed_m_s), num(motion.reversal_s),
      num(motion.duration_s));
  for (std::size_t k = 0; k < results.size(); ++k) {
    const ReversalResult& r = results[k];
    const std::string name =
        fmt::format("{}{}", controllerModeName(r.mode), r.acceleration ? "_a_d" : "");
    std::string overshoots;
    for (std::size_t i = 0; i < r.overshoots.size(); ++i) {
      overshoots += (i ? ", " : "") + num(r.overshoots[i]);
    }
    json += fmt::format(
        "{}\n    \"{}\": {{\"median_error_m\": {}, \"p90_error_m\": {}, \"mean_overshoot_m\": {}, "
        "\"max_overshoot_m\": {}, \"overshoots_m\": [{}], \"left_running\": {}}}",
        k ? "," : "", name, num(r.median_error_m), num(r.p90_error_m), num(r.mean_overshoot_m),
        num(r.max_overshoot_m), overshoots, r.left_running ? "true" : "false");
    std::string csv = "t,error_m,stroke_cmd_m,stroke_ee_m\n";
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      csv += fmt::format("{:.4f},{:.6g},{:.6g},{:.6g}\n", r.t[i], r.error[i], r.stroke_cmd[i],
                         r.stroke_ee[i]);
    }
    const auto path = std::filesystem::path(dir) / fmt::format("acceleration_{}.csv", name);
    writeText(path, csv);
    files.push_back(path.string());
  }
  json += "\n  }\n}\n";
  const auto path = std::filesystem::path(dir) / "acceleration.json";
  writeText(path, json);
  files.push_back(path.string());
  return files;
}

std::string orientationTable(const std::vector<OrientationResult>& results) {
  std::string out = fmt::format("  {:<14} {:>5} {:>12} {:>10} {:>10} {:>12}\n", "mode", "wrist",
                                "angle median", "p90", "max", "position med");
  for (const OrientationResult& r : results) {
    out += fmt::format("  {:<14} {:>5} {:>12.4f} {:>10.4f} {:>10.4f} {:>12.4f}\n",
                       controllerModeName(r.mode), r.wrist ? "yes" : "no", r.median_angle_rad,
                       r.p90_angle_rad, r.max_angle_rad, r.median_position_m);
  }
  const OrientationResult* feedforward = nullptr;
  const OrientationResult* augmented = nullptr;
  const OrientationResult* position_only = nullptr;
  for (const OrientationResult& r : results) {
    if (!r.wrist) {
      position_only = &r;
    } else if (r.mode == ControllerMode::kFeedforward) {
      feedforward = &r;
    } else if (r.mode == ControllerMode::kAugmented) {
      augmented = &r;
    }
  }
  if (augmented && feedforward) {
    out += fmt::format("  angle median augmented / feedforward {:.2f}\n",
                       augmented->median_angle_rad / feedforward->median_angle_rad);
  }
  if (augmented && position_only) {
    out += fmt::format("  position median augmented, with the wrist / without it {:.2f}\n",
                       augmented->median_position_m / position_only->median_position_m);
  }
  return out;
}

std::string reversalTable(const std::vector<ReversalResult>& results) {
  std::string out = fmt::format("  {:<14} {:>5} {:>10} {:>10} {:>14} {:>13}\n", "mode", "a_d",
                                "median", "p90", "mean overshoot", "max overshoot");
  for (const ReversalResult& r : results) {
    out += fmt::format("  {:<14} {:>5} {:>10.4f} {:>10.4f} {:>14.4f} {:>13.4f}\n",
                       controllerModeName(r.mode), r.acceleration ? "yes" : "no", r.median_error_m,
                       r.p90_error_m, r.mean_overshoot_m, r.max_overshoot_m);
  }
  return out;
}

}  // namespace tether
