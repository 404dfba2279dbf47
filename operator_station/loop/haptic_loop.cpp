#include "operator_station/loop/haptic_loop.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Geometry>

#include "common/log.hpp"
#include "protocol/validation.hpp"

namespace tether {
namespace {
constexpr std::size_t kMaxRoundTrips = 200'000;

/// v shortened to at most 0.99 of the wire's bound (a target beyond it would be refused whole);
/// returns whether it was.
bool saturate(Eigen::Vector3d& v, double bound) {
  const double limit = 0.99 * bound;
  if (!(v.norm() > limit)) return false;
  v *= limit / v.norm();
  return true;
}
}  // namespace

HapticLoop::HapticLoop(const Clock& clock, HapticDevice& device, OperatorLink& link,
                       HapticLoopParameters parameters)
    : clock_(clock),
      device_(device),
      link_(link),
      parameters_(parameters),
      dt_(1.0 / parameters.rate_hz),
      t0_(clock.now()),
      clutch_(parameters.clutch_mode),
      coupling_(parameters.coupling),
      orientation_(parameters.coupling),
      acceleration_(1.0 / parameters.rate_hz, parameters.coupling.acceleration_cutoff_hz),
      renderer_(parameters.rendering),
      torque_renderer_(parameters.torque_rendering),
      shaping_(parameters.contact_shaping) {
  if (!(parameters_.rate_hz > 0)) throw std::invalid_argument("haptic loop: rate must be > 0");
  if (parameters_.passivity != PassivityLayer::kOff) {
    passivity_.emplace(dt_, parameters_.passivity_max_damping_ns_per_m,
                       parameters_.passivity_method);
    rotational_passivity_.emplace(dt_, parameters_.passivity_max_rotational_damping_nms_per_rad,
                                  parameters_.passivity_method);
  }
  if (parameters_.passivity == PassivityLayer::kTwoPort) {
    // The arm's damping at the handle in the port's units: x_d = s x_h, F_device = s_f F_c.
    const double s_ps_f = parameters_.coupling.scale * parameters_.rendering.scale;
    // The rotational axes: the orientation target turns s_R times the handle's turn,
    // tau_device = s_t tau_c.
    const double s_rs_t = parameters_.coupling.rotation_scale * parameters_.torque_rendering.scale;
    two_port_.emplace(parameters_.two_port, newEnergySession(), s_ps_f > 0 ? 1.0 / s_ps_f : 0.0,
                      s_rs_t > 0 ? 1.0 / s_rs_t : 0.0);
  }
  round_trips_.reserve(kMaxRoundTrips);
  row_.resize(recorderColumns().size());
}

std::vector<std::string> HapticLoop::recorderColumns() {
  return {"t",         "x_h",
          "y_h",       "z_h",
          "vx_h",      "vy_h",
          "vz_h",      "clutch",
          "x_d",       "y_d",
          "z_d",       "vx_d",
          "vy_d",      "vz_d",
          "x_ee",      "y_ee",
          "z_ee",      "fx_w",
          "fy_w",      "fz_w",
          "fx_dev",    "fy_dev",
          "fz_dev",    "feedback_age",
          "rendering", "passivity_energy"};
}

void HapticLoop::tick() {
  const TimeNs now = clock_.now();
  state_.t_s = nsToSeconds(now - t0_);
  state_.device = device_.read();
  ++counters_.ticks;
  if (!specs_read_) readDeviceSpecs();

  if (link_.takeRobotPose(pose_)) {
    T_wr_ = yawFrame(pose_.base_world);
    state_.ee_world = pose_.ee_world;
    ee_rotation_world_ = pose_.ee_rotation_world;
    if (!state_.robot_known) {
      coupling_.reset(worldToRobotPoint(T_wr_, pose_.ee_world));
      orientation_.reset(T_wr_.rotation.transpose() * ee_rotation_world_);
      T_coupling_ = T_wr_;
      hand_x_d_world_ = pose_.ee_world;
    }
    state_.robot_known = true;
  }
  if (!state_.robot_known) {
    // Nothing to couple to yet: no target goes out, no force comes in.
    device_.commandForce(Eigen::Vector3d::Zero());
    record();
    return;
  }

  // A device that faulted reads as disconnected: no hand is known to be on it, and the clutch lets
  // go even in toggle mode, so x_d stays where it was and nothing is rendered.
  const bool device_lost = device_.status().cause == ForceOffCause::kDisconnected;
  const bool button = (state_.device.buttons >> parameters_.clutch_button) & 1u;
  state_.deadman_held =
      !device_lost && (parameters_.deadman_button < 0 ||
                       ((state_.device.buttons >> parameters_.deadman_button) & 1u));
  state_.clutch_engaged = clutch_.update(button && state_.deadman_held);
  if (device_lost && state_.clutch_engaged) {
    clutch_.release();
    state_.clutch_engaged = false;
  }
  Eigen::Vector3d hand = state_.device.position_m;
  Eigen::Vector3d hand_v = state_.device.velocity_m_s;
  if (parameters_.walk) driveBase(now, hand, hand_v);
  if (clutch_.justEngaged()) {
    if (parameters_.walk) {
      // Walking: each stroke couples in the robot's yaw frame as it is now, from the target where
      // it was left in F_w.
      T_coupling_ = T_wr_;
      coupling_.reset(worldToRobotPoint(T_coupling_, hand_x_d_world_));
    }
    coupling_.engage(hand, worldToRobotPoint(couplingFrame(), state_.ee_world));
    if (state_.device.has_orientation && parameters_.coupling.orientation) {
      orientation_.engage(state_.device.orientation,
                          couplingFrame().rotation.transpose() * ee_rotation_world_);
    }
    acceleration_.reset();
    ++counters_.clutch_engagements;
  }
  const TargetRobotFrame& target = coupling_.update(hand, hand_v, state_.clutch_engaged);
  state_.target.seq = ++seq_;
  state_.target.stamp_ns = now;
  hand_x_d_world_ = robotToWorldPoint(couplingFrame(), target.x_d);
  state_.target.x_d_world = hand_x_d_world_;
  state_.target.v_d_world = couplingFrame().rotation * target.v_d;
  coupleOrientation();
  coupleAcceleration(target);
  if (two_port_) {
    shaping_.update(hand_x_d_world_, couplingFrame().rotation * target.v_d,
                    have_wrench_ ? wrench_.force_world : Eigen::Vector3d::Zero(), round_trip_s_,
                    dt_, state_.target.x_d_world, state_.target.v_d_world);
  }
  // The base command carries the target (driveBase): its velocity is part of v_d.
  if (!base_command_.isZero()) {
    state_.target.v_d_world +=
        T_wr_.rotation * Eigen::Vector3d(base_command_.velocity_robot.x(),
                                         base_command_.velocity_robot.y(), 0.0) +
        base_command_.yaw_rate *
            Eigen::Vector3d::UnitZ().cross(hand_x_d_world_ - T_wr_.translation);
  }
  state_.target.clutch_engaged = state_.clutch_engaged;
  state_.target.walk_enabled = parameters_.walk;
  state_.target.base_velocity_robot = base_command_.velocity_robot;
  state_.target.base_yaw_rate = base_command_.yaw_rate;
  if (two_port_) state_.target.energy = two_port_->packet();
  link_.publishTarget(state_.target);
  ++counters_.targets_sent;

  WrenchSample incoming;
  const bool new_wrench = link_.takeWrench(incoming);
  if (new_wrench) {
    wrench_ = incoming;
    have_wrench_ = true;
    sayWalkMismatch();
    ++counters_.wrenches_received;
    if (wrench_.applied_target_seq > last_echo_seq_ && wrench_.applied_target_seq > 0) {
      last_echo_seq_ = wrench_.applied_target_seq;
      const TimeNs rtt = now - wrench_.applied_target_stamp_ns;
      const double rtt_s = nsToSeconds(rtt);
      round_trip_s_ = round_trip_s_ > 0 ? round_trip_s_ + 0.05 * (rtt_s - round_trip_s_) : rtt_s;
      if (round_trips_.size() < kMaxRoundTrips) {
        round_trips_.push_back(rtt);
      } else {
        round_trips_[round_trip_next_] = rtt;
        round_trip_next_ = (round_trip_next_ + 1) % kMaxRoundTrips;
      }
    }
  }
  state_.force_world = have_wrench_ ? wrench_.force_world : Eigen::Vector3d::Zero();
  state_.torque_world = have_wrench_ ? wrench_.torque_world : Eigen::Vector3d::Zero();
  state_.feedback_age_s = have_wrench_ ? nsToSeconds(now - wrench_.received_ns)
                                       : std::numeric_limits<double>::infinity();

  const Eigen::Vector3d force_h = worldToDeviceVector(
      couplingFrame(), parameters_.coupling.device_to_robot, state_.force_world);
  Eigen::Vector3d command = renderer_.update(dt_, force_h, state_.feedback_age_s);
  if (!state_.deadman_held) command.setZero();
  const Eigen::Vector3d rendered_before_passivity = command;
  command = applyPassivity(command, new_wrench, now);
  const Eigen::Vector3d haptic = command;  // what observers see: the robot's force as rendered
  if (rate_band_) {
    // The band's spring (zero inside its inner radius): a local cue, not the robot's force,
    // saturated with it at the limit.
    command += rate_band_->output().force_h;
    const double max = parameters_.rendering.max_force_n;
    if (command.norm() > max) command *= max / command.norm();
  }
  state_.force_device = command;
  state_.rendering = renderer_.state();
  const Eigen::Vector3d torque = renderTorque();
  state_.torque_device = torque;
  if (renders_torque_) {
    device_.commandWrench(command, torque);
  } else {
    device_.commandForce(command);
  }
  publishRendered(haptic, rendered_before_passivity - haptic, torque, torque_cut_, now);
  counters_.max_force_n = std::max(counters_.max_force_n, command.norm());
  counters_.sum_force_n += command.norm();
  record();
}

void HapticLoop::coupleOrientation() {
  // A device without a wrist (or orientation off) sends none: the robot keeps its fixed one.
  TargetCommand& out = state_.target;
  const bool engaged = state_.clutch_engaged && state_.device.has_orientation;
  const OrientationTargetRobotFrame& r =
      orientation_.update(state_.device.orientation, state_.device.angular_velocity_rad_s, engaged);
  out.has_orientation = parameters_.coupling.orientation && orientation_.anchored();
  if (!out.has_orientation) return;
  out.orientation_d_world = Eigen::Quaterniond(couplingFrame().rotation * r.R_d).normalized();
  out.omega_d_world = couplingFrame().rotation * r.omega_d;
  if (saturate(out.omega_d_world, TargetLimits{}.max_angular_velocity_radps) &&
      !said_omega_saturated_) {
    said_omega_saturated_ = true;
    spdlog::warn("operator_station: omega_d saturated at the wire's bound ({} rad/s)",
                 TargetLimits{}.max_angular_velocity_radps);
  }
}

void HapticLoop::coupleAcceleration(const TargetRobotFrame& target) {
  TargetCommand& out = state_.target;
  out.has_acceleration = parameters_.coupling.send_acceleration;
  if (!out.has_acceleration) return;
  const DeviceReading& d = state_.device;
  if (!said_acceleration_source_) {
    said_acceleration_source_ = true;
    if (d.has_acceleration) {
      spdlog::info("operator_station: a_d is the device's own handle acceleration (no delay)");
    } else {
      spdlog::info(
          "operator_station: the device measures no acceleration: a_d is its velocity "
          "differentiated and low-passed at {} Hz, {:.1f} ms late",
          parameters_.coupling.acceleration_cutoff_hz, 1e3 * acceleration_.delaySeconds());
    }
  }
  const Eigen::Vector3d a_h =
      d.has_acceleration ? d.acceleration_m_s2 : acceleration_.update(d.velocity_m_s);
  Eigen::Vector3d a_r = Eigen::Vector3d::Zero();
  if (state_.clutch_engaged) {
    a_r = parameters_.coupling.scale * (parameters_.coupling.device_to_robot * a_h);
    const CouplingParameters& c = parameters_.coupling;
    for (int i = 0; i < 3; ++i) {
      // Held at a workspace limit: the target does not accelerate along this axis.
      const bool held =
          target.x_d(i) == c.target_min_robot(i) || target.x_d(i) == c.target_max_robot(i);
      if (held) a_r(i) = 0.0;
    }
  }
  out.a_d_world = couplingFrame().rotation * a_r;
  // A hand shaken in contact can exceed what the wire accepts: the target would be refused whole.
  if (saturate(out.a_d_world, TargetLimits{}.max_acceleration_mps2) && !said_a_saturated_) {
    said_a_saturated_ = true;
    spdlog::warn("operator_station: a_d saturated at the wire's bound ({} m/s^2)",
                 TargetLimits{}.max_acceleration_mps2);
  }
}

Eigen::Vector3d HapticLoop::applyPassivity(const Eigen::Vector3d& command, bool new_wrench,
                                           TimeNs now) {
  // The operator port's flow: the hand's target (the shaping is inside the channel).
  const Eigen::Vector3d dx_d =
      have_last_x_d_ ? Eigen::Vector3d(hand_x_d_world_ - last_x_d_world_) : Eigen::Vector3d::Zero();
  last_x_d_world_ = hand_x_d_world_;
  have_last_x_d_ = true;
  if (two_port_ && new_wrench && wrench_.energy.session != 0) {
    two_port_->receive(wrench_.energy, now);
  }
  if (two_port_ && two_port_->peer().peerSession() != 0) {
    // The operator port in robot units and F_w: F_c = R_wh f_device / s_f, its flow the target's
    // motion; the controller scales F_c per axis, which maps back to a device force no larger.
    const Eigen::Matrix3d& R_rh = parameters_.coupling.device_to_robot;
    const double s_f = parameters_.rendering.scale;
    const Transform& T = couplingFrame();
    const Eigen::Vector3d f_c = deviceToWorldVector(T, R_rh, command) / s_f;
    return worldToDeviceVector(T, R_rh, two_port_->update(f_c, dx_d, dt_, handOn())) * s_f;
  }
  if (two_port_ && have_wrench_ && !warned_unpaired_) {
    warned_unpaired_ = true;
    spdlog::warn(
        "operator_station: the robot sends no passivity energy (its layer is not two_port): "
        "the device port's one-port controller keeps the contact passive instead");
  }
  if (!passivity_) return command;
  Eigen::Vector3d out = passivity_->update(command, state_.device.velocity_m_s);
  const double max = parameters_.rendering.max_force_n;
  if (out.norm() > max) out *= max / out.norm();
  state_.passivity_energy = passivity_->energy();
  state_.passivity_damping = passivity_->damping();
  return out;
}

void HapticLoop::sayWalkMismatch() {
  if (said_walk_mismatch_ || wrench_.robot_walks == parameters_.walk) return;
  said_walk_mismatch_ = true;
  if (parameters_.walk) {
    spdlog::warn(
        "operator_station: walk: this station walks (walk.enabled) but the robot does not: the "
        "target beyond the robot's workspace box is clamped to it by the server, and the base "
        "command is not followed");
  } else {
    spdlog::warn(
        "operator_station: walk: the robot walks (walk.enabled) but this station does not: x_d "
        "stays in the station's box about the base, so the robot does not walk after it");
  }
}

void HapticLoop::driveBase(TimeNs now, Eigen::Vector3d& hand, Eigen::Vector3d& hand_v) {
  BaseCommand goal;
  state_.in_rate_band = false;
  if (rate_band_) {
    const RateBandOutput& band = rate_band_->update(
        hand, hand_v, parameters_.coupling.device_to_robot, state_.clutch_engaged, dt_);
    hand = band.hand_h;
    hand_v = band.hand_velocity_h;
    goal = band.command;
    state_.in_rate_band = band.in_band;
  }
  if (base_input_ != nullptr) {
    const BaseCommand second = base_input_->read(now);
    if (!second.isZero()) goal = second;
  }
  // A released deadman or clutch commands zero at once: the base stops with the hand's authority
  // (the robot brakes at its own walk.acceleration), and the target no longer moves with it, so
  // the next stroke starts where the robot was left. Clutched, the command ramps.
  if (!state_.deadman_held || !state_.clutch_engaged) {
    base_command_ = BaseCommand{};
  } else {
    base_command_ = rateLimited(base_command_, goal, parameters_.rate_band.max_accel_m_s2,
                                parameters_.base_yaw_accel_rad_s2, dt_);
  }
  state_.base_command = base_command_;
  if (base_command_.isZero()) return;
  // The commanded motion of the base over this tick, in its yaw frame now: the target (in the
  // coupling frame) goes with it, turned about the base's vertical axis.
  const double turn = base_command_.yaw_rate * dt_;
  const Eigen::Matrix3d R_turn =
      Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d step =
      T_wr_.rotation * Eigen::Vector3d(base_command_.velocity_robot.x() * dt_,
                                       base_command_.velocity_robot.y() * dt_, 0.0);
  const Eigen::Vector3d pivot = T_wr_.translation;
  T_coupling_.translation = pivot + R_turn * (T_coupling_.translation - pivot) + step;
  T_coupling_.rotation = R_turn * T_coupling_.rotation;
}

Eigen::Vector3d HapticLoop::renderTorque() {
  torque_cut_.setZero();
  const ForceRenderingParameters& p = parameters_.torque_rendering;
  if (!renders_torque_) {
    if (!said_torque_dropped_ && p.scale * state_.torque_world.norm() > p.deadband_n) {
      said_torque_dropped_ = true;
      spdlog::warn(
          "operator_station: the robot measures {:.3f} N m about the tool point, but device '{}' "
          "renders no torque: the torque is dropped",
          state_.torque_world.norm(), device_.name());
    }
    return Eigen::Vector3d::Zero();
  }
  const Eigen::Matrix3d& R_rh = parameters_.coupling.device_to_robot;
  const Eigen::Vector3d torque_h = worldToDeviceVector(couplingFrame(), R_rh, state_.torque_world);
  Eigen::Vector3d torque = torque_renderer_.update(dt_, torque_h, state_.feedback_age_s);
  if (!state_.deadman_held) torque.setZero();
  if (two_port_ && two_port_->peer().peerSession() != 0 && p.scale > 0) {
    // The rotational port in robot units and F_w, its flow the orientation target's rotation: s_R
    // times the handle's (the orientation coupling's scale), none without an orientation.
    const DeviceReading& d = state_.device;
    const Eigen::Vector3d dtheta_d =
        d.has_orientation
            ? Eigen::Vector3d(deviceToWorldVector(couplingFrame(), R_rh, d.angular_velocity_rad_s) *
                              (parameters_.coupling.rotation_scale * dt_))
            : Eigen::Vector3d::Zero();
    const Eigen::Vector3d tau_c = deviceToWorldVector(couplingFrame(), R_rh, torque) / p.scale;
    const Eigen::Vector3d out =
        worldToDeviceVector(couplingFrame(), R_rh,
                            two_port_->updateRotation(tau_c, dtheta_d, dt_)) *
        p.scale;
    torque_cut_ = torque - out;
    torque = out;
    return torque;
  }
  if (!rotational_passivity_) return torque;  // off: rendered as it comes, like the force
  // The one-port layer at the device's rotational port (and two_port's fallback while the robot
  // sends no energy), observed with the handle's angular velocity. A handle whose turn the device
  // does not measure cannot be observed: its torque is not rendered.
  if (!state_.device.has_orientation) {
    if (!said_torque_unobserved_ && torque.norm() > 0.0) {
      said_torque_unobserved_ = true;
      spdlog::warn(
          "operator_station: device '{}' renders torque but measures no angular velocity: the "
          "passivity layer cannot observe its rotational port, so the torque is not rendered",
          device_.name());
    }
    torque_cut_ = torque;
    return Eigen::Vector3d::Zero();
  }
  Eigen::Vector3d out = rotational_passivity_->update(torque, state_.device.angular_velocity_rad_s);
  if (out.norm() > p.max_force_n) out *= p.max_force_n / out.norm();
  state_.passivity_rotational_energy = rotational_passivity_->energy();
  torque_cut_ = torque - out;
  return out;
}

void HapticLoop::publishRendered(const Eigen::Vector3d& force, const Eigen::Vector3d& force_cut,
                                 const Eigen::Vector3d& torque, const Eigen::Vector3d& torque_cut,
                                 TimeNs now) {
  // For observers, in F_w and robot units; the link publishes it off this thread.
  const double s_f = parameters_.rendering.scale;
  const double s_t = parameters_.torque_rendering.scale;
  const Eigen::Matrix3d& R_rh = parameters_.coupling.device_to_robot;
  const double to_robot = s_f > 0 ? 1.0 / s_f : 0.0;
  const double to_robot_torque = s_t > 0 ? 1.0 / s_t : 0.0;
  RenderedForce& r = state_.rendered;
  r.seq = ++rendered_seq_;
  r.stamp_ns = now;
  r.force_world = deviceToWorldVector(couplingFrame(), R_rh, force) * to_robot;
  r.measured_force_world = state_.force_world;
  r.wrench_seq = have_wrench_ ? wrench_.seq : 0;
  r.passivity_cut_world = deviceToWorldVector(couplingFrame(), R_rh, force_cut) * to_robot;
  r.torque_world = deviceToWorldVector(couplingFrame(), R_rh, torque) * to_robot_torque;
  r.measured_torque_world = state_.torque_world;
  r.passivity_torque_cut_world =
      deviceToWorldVector(couplingFrame(), R_rh, torque_cut) * to_robot_torque;
  r.clutch_engaged = state_.clutch_engaged;
  r.deadman_held = state_.deadman_held;
  link_.publishRendered(r);
}

void HapticLoop::readDeviceSpecs() {
  specs_read_ = true;
  const DeviceSpecs specs = device_.specs();
  if (parameters_.walk && parameters_.rate_band.enabled) {
    RateBandParameters band = parameters_.rate_band;
    if (band.workspace_radius_m <= 0) band.workspace_radius_m = specs.workspace_radius_m;
    if (band.workspace_radius_m > 0) {
      rate_band_.emplace(band);
      spdlog::info(
          "operator_station: the rate band drives the base from {:.1f} mm of horizontal hand "
          "excursion ({:.0f} % of the {:.1f} mm workspace), up to {:.2f} m/s at its edge",
          rate_band_->innerRadius() * 1e3, (1.0 - band.band_fraction) * 100.0,
          band.workspace_radius_m * 1e3, band.max_speed_m_s);
    } else {
      spdlog::warn(
          "operator_station: device '{}' states no workspace radius and walk.rate_band has none: "
          "the rate band is off (set walk.rate_band.workspace_radius_m)",
          device_.name());
    }
  }
  if (specs.max_force_n > 0 && specs.max_force_n < parameters_.rendering.max_force_n) {
    // The rendering saturates at what the device can render, so that its deadband, ramp and the
    // passivity layer's bound work on the force the hand really gets.
    spdlog::info(
        "operator_station: device '{}' renders at most {:.3g} N: the force rendering saturates "
        "there (device.sim.max_force_n is {:.3g} N)",
        device_.name(), specs.max_force_n, parameters_.rendering.max_force_n);
    parameters_.rendering.max_force_n = specs.max_force_n;
    renderer_ = ForceRenderer(parameters_.rendering);
  }
  renders_torque_ = specs.renders_torque;
  if (renders_torque_ && specs.max_torque_nm > 0 &&
      specs.max_torque_nm < parameters_.torque_rendering.max_force_n) {
    // The same for the torque: the lower of the two limits.
    spdlog::info(
        "operator_station: device '{}' renders at most {:.3g} N m: the torque rendering saturates "
        "there (rendering.max_torque_nm is {:.3g} N m)",
        device_.name(), specs.max_torque_nm, parameters_.torque_rendering.max_force_n);
    parameters_.torque_rendering.max_force_n = specs.max_torque_nm;
    torque_renderer_ = ForceRenderer(parameters_.torque_rendering);
  }
}

bool HapticLoop::handOn() const {
  return parameters_.deadman_button >= 0 ? state_.deadman_held : parameters_.hand_always_on;
}

void HapticLoop::record() {
  if (recorder_ == nullptr) return;
  const auto& s = state_;
  std::size_t i = 0;
  auto put3 = [&](const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) row_[i++] = v(k);
  };
  row_[i++] = s.t_s;
  put3(s.device.position_m);
  put3(s.device.velocity_m_s);
  row_[i++] = s.clutch_engaged ? 1.0 : 0.0;
  put3(s.target.x_d_world);
  put3(s.target.v_d_world);
  put3(s.ee_world);
  put3(s.force_world);
  put3(s.force_device);
  row_[i++] = std::isfinite(s.feedback_age_s) ? s.feedback_age_s : -1.0;
  row_[i++] = static_cast<double>(s.rendering);
  row_[i++] = s.passivity_energy;
  recorder_->record(row_);
}

}  // namespace tether
