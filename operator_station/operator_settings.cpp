#include "operator_station/operator_settings.hpp"

#include <cmath>

#include "common/config.hpp"
#include "common/settings_table.hpp"
#include "protocol/validation.hpp"

namespace tether {
namespace {

const auto kPositive = [](double v) {
  return v > 0;
};
const auto kNonNegative = [](double v) {
  return v >= 0;
};
// The base command's speed and yaw rate within what a robot server accepts in a target: beyond
// it every target the station sends while driving would be refused whole, x_d with it.
const TargetLimits kWire;
const auto kBaseSpeed = [](double v) {
  return v > 0 && v <= kWire.max_base_speed_mps;
};
const auto kBaseYawRate = [](double v) {
  return v > 0 && v <= kWire.max_base_yaw_rate_radps;
};
const std::string kBaseSpeedBound = "must be in (0, " + describeSetting(kWire.max_base_speed_mps) +
                                    "] m/s (the base command a robot server accepts)";
const std::string kBaseYawRateBound = "must be in (0, " +
                                      describeSetting(kWire.max_base_yaw_rate_radps) +
                                      "] rad/s (the base command a robot server accepts)";

Eigen::Vector3d unit(const ConfigNode& node, const std::string& key,
                     const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d v = node.getOr<Eigen::Vector3d>(key, fallback);
  if (!(v.norm() > 1e-9)) node.fail(key, "must be a non-zero vector");
  return v.normalized();
}

void readLoop(const ConfigNode& node, OperatorSettings& s) {
  s.loop.rate_hz = node.getOr<double>(
      "rate_hz", 1000.0, [](double v) { return v >= 100 && v <= 10000; },
      "must be in [100, 10000]");
  s.realtime_priority = node.getOr<int>(
      "realtime_priority", 80, [](int v) { return v >= 0 && v <= 99; }, "must be in [0, 99]");
  s.rendered_rate_hz = node.getOr<double>(
      "rendered_rate_hz", 100.0, [](double v) { return v >= 0 && v <= 100; },
      "must be in [0, 100] Hz (0: not published)");
}

void readClutch(const ConfigNode& node, OperatorSettings& s) {
  const std::string mode = node.getOr<std::string>(
      "mode", "hold", [](const std::string& m) { return m == "hold" || m == "toggle"; },
      "must be hold or toggle");
  s.loop.clutch_mode = mode == "hold" ? ClutchMode::kHold : ClutchMode::kToggle;
  s.loop.clutch_button = node.getOr<int>(
      "button", 0, [](int b) { return b >= 0 && b < 32; }, "must be in [0, 31]");
  s.sim_device.clutch_button = s.loop.clutch_button;
  s.loop.deadman_button = node.getOr<int>(
      "deadman_button", -1, [](int b) { return b >= -1 && b < 32; },
      "must be -1 (none) or in [0, 31]");
  if (s.loop.deadman_button == s.loop.clutch_button) {
    node.fail("deadman_button",
              "must differ from clutch.button (got " + std::to_string(s.loop.deadman_button) + ")");
  }
}

void readCoupling(const ConfigNode& node, OperatorSettings& s) {
  auto& c = s.loop.coupling;
  c.scale = node.getOr<double>("scale", c.scale, kPositive, "must be > 0");
  const double yaw_deg = node.getOr<double>("device_yaw_in_robot_deg", 0.0);
  c.device_to_robot = eulerZyxToRotation<double>(Eigen::Vector3d(yaw_deg * M_PI / 180.0, 0, 0));
  c.target_min_robot = node.getOr<Eigen::Vector3d>("target_min_robot", c.target_min_robot);
  c.target_max_robot = node.getOr<Eigen::Vector3d>("target_max_robot", c.target_max_robot);
  if ((c.target_min_robot.array() > c.target_max_robot.array()).any()) {
    node.fail("target_min_robot", "must be <= target_max_robot on every axis");
  }
  const std::string reanchor = node.getOr<std::string>(
      "reanchor", "last_target",
      [](const std::string& r) { return r == "last_target" || r == "end_effector"; },
      "must be last_target or end_effector");
  c.reanchor =
      reanchor == "last_target" ? ReanchorSource::kLastTarget : ReanchorSource::kEndEffector;
  c.orientation = node.getOr<bool>("orientation", c.orientation);
  c.rotation_scale =
      node.getOr<double>("rotation_scale", c.rotation_scale, kPositive, "must be > 0");
  c.send_acceleration = node.getOr<bool>("send_acceleration", c.send_acceleration);
  c.acceleration_cutoff_hz = node.getOr<double>("acceleration_cutoff_hz", c.acceleration_cutoff_hz,
                                                kPositive, "must be > 0");
}

/// `walk.rate_band`: the device's workspace edge drives the base (teleop/rate_band.hpp).
void readRateBand(const ConfigNode& node, OperatorSettings& s) {
  RateBandParameters& b = s.loop.rate_band;
  b.enabled = node.getOr<bool>("enabled", b.enabled);
  b.workspace_radius_m =
      node.getOr<double>("workspace_radius_m", 0.0, kNonNegative, "must be >= 0 (0: the device's)");
  b.band_fraction = node.getOr<double>(
      "band_fraction", b.band_fraction, [](double f) { return f > 0 && f < 1; },
      "must be in (0, 1)");
  b.max_speed_m_s =
      node.getOr<double>("max_speed_m_s", b.max_speed_m_s, kBaseSpeed, kBaseSpeedBound);
  b.max_accel_m_s2 =
      node.getOr<double>("max_accel_m_s2", b.max_accel_m_s2, kPositive, "must be > 0");
  b.band_stiffness_n_per_m = node.getOr<double>("band_stiffness_n_per_m", b.band_stiffness_n_per_m,
                                                kNonNegative, "must be >= 0");
  b.hysteresis_m = node.getOr<double>("hysteresis_m", b.hysteresis_m, kNonNegative, "must be >= 0");
  s.loop.base_yaw_accel_rad_s2 = node.getOr<double>(
      "yaw_accel_rad_s2", s.loop.base_yaw_accel_rad_s2, kPositive, "must be > 0");
  // The rest together (the radius as the device's when 0: checked again once it is known).
  RateBandParameters check = b;
  if (check.workspace_radius_m <= 0) check.workspace_radius_m = 0.075;
  if (const char* problem = check.problem(); problem[0] != '\0') node.fail("hysteresis_m", problem);
}

/// `walk.base_input`: the second input's limits (--base-input gamepad|keyboard).
void readBaseInput(const ConfigNode& node, OperatorSettings& s) {
  BaseInputParameters& b = s.base_input;
  b.max_speed_m_s =
      node.getOr<double>("max_speed_m_s", b.max_speed_m_s, kBaseSpeed, kBaseSpeedBound);
  b.max_yaw_rate_rad_s = node.getOr<double>("max_yaw_rate_rad_s", b.max_yaw_rate_rad_s,
                                            kBaseYawRate, kBaseYawRateBound);
  b.deadzone = node.getOr<double>(
      "deadzone", b.deadzone, [](double d) { return d >= 0 && d < 1; }, "must be in [0, 1)");
  b.hold_s = node.getOr<double>("hold_s", b.hold_s, kPositive, "must be > 0");
}

/// `walk`: the robot walks (its robot.yaml walk.enabled); the target is held in F_w while the base
/// moves, within these limits about the base at each stroke's start instead of the coupling's.
void readWalk(const ConfigNode& node, OperatorSettings& s) {
  auto& c = s.loop.coupling;
  s.loop.walk = node.getOr<bool>("enabled", false);
  const Eigen::Vector3d lo = node.getOr<Eigen::Vector3d>("target_min_robot", {-2.5, -2.5, 0.0});
  const Eigen::Vector3d hi = node.getOr<Eigen::Vector3d>("target_max_robot", {2.5, 2.5, 1.5});
  if ((lo.array() > hi.array()).any()) {
    node.fail("target_min_robot", "must be <= target_max_robot on every axis");
  }
  readRateBand(node.childOr("rate_band"), s);
  readBaseInput(node.childOr("base_input"), s);
  if (!s.loop.walk) return;
  c.target_min_robot = lo;
  c.target_max_robot = hi;
}

void readRendering(const ConfigNode& node, OperatorSettings& s) {
  auto& r = s.loop.rendering;
  r.scale = node.getOr<double>("scale", r.scale, kNonNegative, "must be >= 0");
  r.lowpass_cutoff_hz =
      node.getOr<double>("lowpass_cutoff_hz", r.lowpass_cutoff_hz, kNonNegative, "must be >= 0");
  r.deadband_n = node.getOr<double>("deadband_n", r.deadband_n, kNonNegative, "must be >= 0");
  r.engage_below_n =
      node.getOr<double>("engage_below_n", r.engage_below_n, kPositive, "must be > 0");
  r.ramp_s = node.getOr<double>("ramp_s", r.ramp_s, kPositive, "must be > 0");
  r.feedback_timeout_s =
      node.getOr<double>("feedback_timeout_s", r.feedback_timeout_s, kPositive, "must be > 0");
  r.fade_s = node.getOr<double>("fade_s", r.fade_s, kPositive, "must be > 0");
  // The torque about the tool point: its own scale, deadband, limit and engagement; the filter,
  // ramp and watchdog are the force's.
  auto& t = s.loop.torque_rendering;
  t.scale = node.getOr<double>("torque_scale", t.scale, kNonNegative, "must be >= 0");
  t.deadband_n =
      node.getOr<double>("torque_deadband_nm", t.deadband_n, kNonNegative, "must be >= 0");
  t.max_force_n = node.getOr<double>("max_torque_nm", t.max_force_n, kPositive, "must be > 0");
  t.engage_below_n =
      node.getOr<double>("torque_engage_below_nm", t.engage_below_n, kPositive, "must be > 0");
  t.lowpass_cutoff_hz = r.lowpass_cutoff_hz;
  t.ramp_s = r.ramp_s;
  t.feedback_timeout_s = r.feedback_timeout_s;
  t.fade_s = r.fade_s;
}

void readPassivity(const ConfigNode& node, OperatorSettings& s) {
  s.loop.passivity = readPassivityLayer(node);
  s.loop.two_port = readTwoPortSettings(node, TwoPortEnd::kOperator, s.loop.two_port);
  const std::string method = node.getOr<std::string>(
      "method", "energy_bounding",
      [](const std::string& m) {
        return m == "energy_bounding" || m == "capped_damper" || m == "observe_only";
      },
      "must be energy_bounding, capped_damper or observe_only");
  s.loop.passivity_method = method == "energy_bounding" ? PassivityMethod::kEnergyBounding
                            : method == "capped_damper" ? PassivityMethod::kCappedDamper
                                                        : PassivityMethod::kObserveOnly;
  s.loop.passivity_max_damping_ns_per_m =
      node.getOr<double>("max_damping_ns_per_m", s.sim_device.specs.max_damping_ns_per_m,
                         kNonNegative, "must be >= 0");
  s.loop.passivity_max_rotational_damping_nms_per_rad = node.getOr<double>(
      "max_rotational_damping_nms_per_rad", s.loop.passivity_max_rotational_damping_nms_per_rad,
      kNonNegative, "must be >= 0");
  auto& c = s.loop.contact_shaping;
  c.enabled = node.getOr<bool>("contact_shaping", c.enabled);
  c.phase_rad = node.getOr<double>("shaping_phase_rad", c.phase_rad, kPositive, "must be > 0");
  c.min_round_trip_s = node.getOr<double>("shaping_min_round_trip_s", c.min_round_trip_s,
                                          kNonNegative, "must be >= 0");
  c.contact_force_n =
      node.getOr<double>("shaping_contact_force_n", c.contact_force_n, kPositive, "must be > 0");
  c.release_hz = node.getOr<double>("shaping_release_hz", c.release_hz, kPositive, "must be > 0");
}

void readSimDevice(const ConfigNode& node, OperatorSettings& s) {
  auto& d = s.sim_device;
  d.mass_kg = node.getOr<double>("mass_kg", d.mass_kg, kPositive, "must be > 0");
  d.damping_ns_per_m =
      node.getOr<double>("damping_ns_per_m", d.damping_ns_per_m, kPositive, "must be > 0");
  d.specs.max_force_n =
      node.getOr<double>("max_force_n", d.specs.max_force_n, kPositive, "must be > 0");
  d.specs.workspace_radius_m = node.getOr<double>("workspace_radius_m", d.specs.workspace_radius_m,
                                                  kPositive, "must be > 0");
  d.specs.max_stiffness_n_per_m = node.getOr<double>(
      "max_stiffness_n_per_m", d.specs.max_stiffness_n_per_m, kPositive, "must be > 0");
  d.specs.max_damping_ns_per_m = node.getOr<double>(
      "max_damping_ns_per_m", d.specs.max_damping_ns_per_m, kNonNegative, "must be >= 0");
  d.wall_stiffness_n_per_m = node.getOr<double>("end_stop_stiffness_n_per_m",
                                                d.wall_stiffness_n_per_m, kPositive, "must be > 0");
  d.max_speed_m_s = node.getOr<double>("max_speed_m_s", d.max_speed_m_s, kPositive, "must be > 0");
  d.watchdog_s = node.getOr<double>("watchdog_s", d.watchdog_s, kPositive, "must be > 0");
}

void readHand(const ConfigNode& node, OperatorSettings& s) {
  auto& h = s.hand;
  h.mass_kg = node.getOr<double>("mass_kg", h.mass_kg, kNonNegative, "must be >= 0");
  h.stiffness_n_per_m =
      node.getOr<double>("stiffness_n_per_m", h.stiffness_n_per_m, kPositive, "must be > 0");
  h.damping_ns_per_m =
      node.getOr<double>("damping_ns_per_m", h.damping_ns_per_m, kNonNegative, "must be >= 0");
}

void readMotion(const ConfigNode& node, OperatorSettings& s) {
  auto& m = s.motion;
  m.amplitude_m = node.getOr<double>("amplitude_m", m.amplitude_m, kPositive, "must be > 0");
  m.bandwidth_hz = node.getOr<double>("bandwidth_hz", m.bandwidth_hz, kPositive, "must be > 0");
  m.circle_radius_m =
      node.getOr<double>("circle_radius_m", m.circle_radius_m, kPositive, "must be > 0");
  m.circle_period_s =
      node.getOr<double>("circle_period_s", m.circle_period_s, kPositive, "must be > 0");
  m.figure_eight_size_m =
      node.getOr<double>("figure_eight_size_m", m.figure_eight_size_m, kPositive, "must be > 0");
  m.figure_eight_period_s = node.getOr<double>("figure_eight_period_s", m.figure_eight_period_s,
                                               kPositive, "must be > 0");
  m.reach_radius_m =
      node.getOr<double>("reach_radius_m", m.reach_radius_m, kPositive, "must be > 0");
  m.reach_move_s = node.getOr<double>("reach_move_s", m.reach_move_s, kPositive, "must be > 0");
  m.reach_hold_s = node.getOr<double>("reach_hold_s", m.reach_hold_s, kNonNegative, "must be >= 0");
  m.zigzag_amplitude_m =
      node.getOr<double>("zigzag_amplitude_m", m.zigzag_amplitude_m, kPositive, "must be > 0");
  m.zigzag_stroke_s =
      node.getOr<double>("zigzag_stroke_s", m.zigzag_stroke_s, kPositive, "must be > 0");
  m.zigzag_advance_m_s = node.getOr<double>("zigzag_advance_m_s", m.zigzag_advance_m_s);
}

void readPush(const ConfigNode& node, OperatorSettings& s) {
  auto& p = s.push;
  p.direction = unit(node, "direction", p.direction);
  p.approach_speed_m_s =
      node.getOr<double>("approach_speed_m_s", p.approach_speed_m_s, kPositive, "must be > 0");
  p.max_travel_m = node.getOr<double>("max_travel_m", p.max_travel_m, kPositive, "must be > 0");
  p.contact_threshold_n =
      node.getOr<double>("contact_threshold_n", p.contact_threshold_n, kPositive, "must be > 0");
  p.target_force_n =
      node.getOr<double>("target_force_n", p.target_force_n, kPositive, "must be > 0");
  p.ramp_s = node.getOr<double>("ramp_s", p.ramp_s, kPositive, "must be > 0");
}

void readLoopback(const ConfigNode& node, OperatorSettings& s) {
  auto& l = s.loopback;
  l.wall_point_world = node.getOr<Eigen::Vector3d>("wall_point_world", l.wall_point_world);
  l.wall_normal_world = unit(node, "wall_normal_world", l.wall_normal_world);
  l.wall_stiffness_n_per_m = node.getOr<double>("wall_stiffness_n_per_m", l.wall_stiffness_n_per_m,
                                                kPositive, "must be > 0");
  l.ee_start_world = node.getOr<Eigen::Vector3d>("ee_start_world", l.ee_start_world);
  l.one_way_delay_s =
      node.getOr<double>("one_way_delay_s", l.one_way_delay_s, kNonNegative, "must be >= 0");
}

}  // namespace

OperatorSettings loadOperatorSettings(const std::string& path) {
  const ConfigFile file = ConfigFile::load(path);
  const ConfigNode root = file.root();
  OperatorSettings s;
  readLoop(root.childOr("loop"), s);
  readClutch(root.childOr("clutch"), s);
  readCoupling(root.childOr("coupling"), s);
  readWalk(root.childOr("walk"), s);
  readRendering(root.childOr("rendering"), s);
  readSimDevice(root.childOr("device").childOr("sim"), s);
  s.loop.rendering.max_force_n = s.sim_device.specs.max_force_n;
  readPassivity(root.childOr("passivity"), s);
  readHand(root.childOr("hand"), s);
  readMotion(root.childOr("motion"), s);
  readPush(root.childOr("push"), s);
  readLoopback(root.childOr("loopback"), s);
  s.security = readSecurityOptions(root.childOr("security"), "operator_station");
  s.network = readDdsNetwork(root.childOr("network"));
  file.finish();
  return s;
}

}  // namespace tether
