#include "protocol/two_port_passivity.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "common/config.hpp"
#include "common/rotations.hpp"
#include "common/settings_table.hpp"

namespace tether {

const char* toString(PassivityLayer layer) {
  switch (layer) {
    case PassivityLayer::kOff:
      return "off";
    case PassivityLayer::kOnePort:
      return "one_port";
    case PassivityLayer::kTwoPort:
      return "two_port";
  }
  return "unknown";
}

PassivityLayer parsePassivityLayer(const std::string& name) {
  for (PassivityLayer l :
       {PassivityLayer::kOff, PassivityLayer::kOnePort, PassivityLayer::kTwoPort}) {
    if (name == toString(l)) return l;
  }
  throw std::invalid_argument("unknown passivity layer '" + name +
                              "' (use off, one_port or two_port)");
}

// ---- observer ----

void PortEnergy::add(const Eigen::Array3d& energy, const Eigen::Array3d& credited) {
  const Eigen::Array3d input = energy.max(0.0);
  const Eigen::Array3d keep = (reserve_ - level(credited)).max(0.0).min(input);
  kept_ += keep;
  advertised_ += input - keep;
  in_ += input;
  out_ -= energy.min(0.0);
}

void PortEnergy::addMargin(const Eigen::Array3d& dissipated, const Eigen::Array3d& credited) {
  margin_ += (margin_cap_ - level(credited)).max(0.0).min(dissipated.max(0.0));
}

Eigen::Array3d PortEnergy::available(const Eigen::Array3d& credited) const {
  return level(credited).max(0.0);
}

void PortEnergy::reset() {
  in_.setZero();
  out_.setZero();
  advertised_.setZero();
  kept_.setZero();
  margin_.setZero();
}

// ---- the peer's energy ----

PeerEnergy::PeerEnergy(std::uint64_t own_session, double max_rate_w)
    : own_session_(own_session), max_rate_w_(max_rate_w) {
  if (own_session == 0) throw std::invalid_argument("passivity: the session id must be non-zero");
  if (!(max_rate_w > 0)) throw std::invalid_argument("passivity: max_energy_rate_w must be > 0");
}

EnergyCredit PeerEnergy::receive(const EnergyPacket& packet, TimeNs now) {
  for (const auto& half : {packet.energy_in, packet.energy_rot_in}) {
    for (double e : half) {
      if (!std::isfinite(e) || e < 0.0) {
        ++malformed_;
        return EnergyCredit::kMalformed;
      }
    }
  }
  if (packet.session == 0) {
    ++malformed_;
    return EnergyCredit::kMalformed;
  }
  bool new_peer = false;
  if (packet.session != peer_session_) {
    peer_session_ = packet.session;
    credited_.setZero();
    credited_rot_.setZero();
    last_credit_ = now;
    ++peer_changes_;
    new_peer = true;
  }
  if (packet.paired_session != own_session_) {
    return new_peer ? EnergyCredit::kNewPeer : EnergyCredit::kUnpaired;
  }
  // The largest total received, growing no faster than the rate cap since the last credit.
  const double allowance = max_rate_w_ * std::max(0.0, nsToSeconds(now - last_credit_));
  last_credit_ = now;
  bool capped = false;
  const auto credit = [&](const std::array<double, kEnergyAxes>& claims, Eigen::Array3d& credited) {
    for (int i = 0; i < kEnergyAxes; ++i) {
      const double claimed = claims[static_cast<std::size_t>(i)];
      if (claimed <= credited(i)) continue;
      const double limit = credited(i) + allowance;
      if (claimed > limit) {
        credited(i) = limit;
        capped = true;
      } else {
        credited(i) = claimed;
      }
    }
  };
  credit(packet.energy_in, credited_);
  credit(packet.energy_rot_in, credited_rot_);
  if (capped) ++capped_;
  if (new_peer) return EnergyCredit::kNewPeer;
  return capped ? EnergyCredit::kCapped : EnergyCredit::kCredited;
}

std::uint64_t newEnergySession() {
  std::random_device entropy;
  std::uint64_t id = 0;
  while (id == 0) id = (std::uint64_t{entropy()} << 32) ^ entropy();
  return id;
}

namespace {

using TP = TwoPortSettings;
// Each end's keys; validate() checks both.
constexpr SettingsField<TwoPortSettings> kOperatorFields[] = {
    {"max_energy_rate_w", &TP::max_energy_rate_w, Bound::positive()},
    {"reserve_j", &TP::reserve_j, Bound::nonNegative()},
    {"force_recovery_per_s", &TP::force_recovery_per_s, Bound::positive()},
    {"force_fade_s", &TP::force_fade_s, Bound::nonNegative()},
    {"arm_damping_ns_per_m", &TP::arm_damping_ns_per_m, Bound::nonNegative()},
    {"voluntary_band_hz", &TP::voluntary_band_hz, Bound::positive()},
    {"margin_cap_j", &TP::margin_cap_j, Bound::nonNegative()},
    {"damping_ns_per_m", &TP::damping_ns_per_m, Bound::nonNegative()},
    {"damping_level_j", &TP::damping_level_j, Bound::positive()},
    {"rotation_damping_nms_per_rad", &TP::rotation_damping_nms_per_rad, Bound::nonNegative()},
};
constexpr SettingsField<TwoPortSettings> kRobotFields[] = {
    {"max_energy_rate_w", &TP::max_energy_rate_w, Bound::positive()},
    {"reserve_j", &TP::reserve_j, Bound::nonNegative()},
    {"drift_gain_per_s", &TP::drift_gain_per_s, Bound::nonNegative()},
    {"drift_max_speed_m_s", &TP::drift_max_speed_m_s, Bound::nonNegative()},
    {"drift_free_gain_per_s", &TP::drift_free_gain_per_s, Bound::nonNegative()},
    {"drift_free_max_speed_m_s", &TP::drift_free_max_speed_m_s, Bound::nonNegative()},
    {"drift_contact_force_n", &TP::drift_contact_force_n, Bound::nonNegative()},
    {"drift_deadband_m", &TP::drift_deadband_m, Bound::nonNegative()},
    {"drift_max_angular_speed_rad_s", &TP::drift_max_angular_speed_rad_s, Bound::nonNegative()},
    {"drift_free_max_angular_speed_rad_s", &TP::drift_free_max_angular_speed_rad_s,
     Bound::nonNegative()},
    {"drift_contact_torque_nm", &TP::drift_contact_torque_nm, Bound::nonNegative()},
    {"drift_deadband_rad", &TP::drift_deadband_rad, Bound::nonNegative()},
};
constexpr SettingsTable<TwoPortSettings> kOperatorTable{"passivity.", kOperatorFields};
constexpr SettingsTable<TwoPortSettings> kRobotTable{"passivity.", kRobotFields};

}  // namespace

TwoPortSettings robotTwoPortDefaults() {
  TwoPortSettings s;
  s.reserve_j = 0.5;
  return s;
}

void TwoPortSettings::validate() const {
  checkFields(kOperatorTable, *this);
  checkFields(kRobotTable, *this);
}

PassivityLayer readPassivityLayer(const ConfigNode& node) {
  if (node.has("layer") && node.has("enabled")) {
    node.fail("enabled", "give layer (off, one_port, two_port) or the older enabled, not both");
  }
  if (node.has("layer")) {
    const std::string name = node.get<std::string>("layer");
    try {
      return parsePassivityLayer(name);
    } catch (const std::invalid_argument&) {
      node.fail("layer", "must be off, one_port or two_port (got '" + name + "')");
    }
  }
  return node.getOr<bool>("enabled", false) ? PassivityLayer::kOnePort : PassivityLayer::kOff;
}

TwoPortSettings readTwoPortSettings(const ConfigNode& node, TwoPortEnd end, TwoPortSettings s) {
  readValidated(node, end == TwoPortEnd::kOperator ? kOperatorTable : kRobotTable, s);
  return s;
}

namespace {

EnergyPacket packetOf(const PortEnergy& own, const PortEnergy& own_rot, const PeerEnergy& peer) {
  EnergyPacket p;
  p.session = peer.ownSession();
  p.paired_session = peer.peerSession();
  for (int i = 0; i < kEnergyAxes; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p.energy_in[k] = own.advertised()(i);
    p.energy_out[k] = own.out()(i);
    p.energy_rot_in[k] = own_rot.advertised()(i);
    p.energy_rot_out[k] = own_rot.out()(i);
  }
  return p;
}

/// The operator side's controller on one half (forces or torques) of a tick: the damper as the
/// budget runs low, then the cut of an axis whose release this tick exceeds its budget; scale
/// holds each axis's cut (it grows back at recovery_per_s). Returns the effort to render.
Eigen::Vector3d impedanceStep(const TwoPortSettings& settings, double damper,
                              const Eigen::Array3d& budget, const Eigen::Vector3d& wanted_effort,
                              const Eigen::Vector3d& flow, double dt, Eigen::Array3d& scale,
                              bool& limited) {
  const Eigen::Vector3d v = dt > 0 ? Eigen::Vector3d(flow / dt) : Eigen::Vector3d::Zero();
  Eigen::Vector3d out = wanted_effort;
  const double horizon = std::max(1.0, settings.force_fade_s / dt);
  for (int i = 0; i < kEnergyAxes; ++i) {
    // The damper first: -alpha v never releases energy, and is nothing for a hand held still.
    const double shortfall = std::clamp(1.0 - budget(i) / settings.damping_level_j, 0.0, 1.0);
    const double wanted = wanted_effort(i) - damper * shortfall * v(i);
    // The effort does work on the hand (energy out of the channel) when e . dx > 0.
    const double release = wanted * flow(i);
    double allowed = 1.0;
    if (release * horizon > budget(i)) allowed = budget(i) / (release * horizon);
    scale(i) = std::min(allowed, scale(i) + settings.force_recovery_per_s * dt);
    if (scale(i) < 1.0) limited = true;
    out(i) = scale(i) * wanted;
  }
  return out;
}

}  // namespace

// ---- robot side ----

RobotPortPassivity::RobotPortPassivity(const TwoPortSettings& settings, std::uint64_t session)
    : settings_((settings.validate(), settings)),
      own_(settings.reserve_j),
      own_rot_(settings.reserve_j),
      peer_(session, settings.max_energy_rate_w) {}

void RobotPortPassivity::receive(const EnergyPacket& packet, TimeNs now) {
  if (peer_.receive(packet, now) == EnergyCredit::kNewPeer) {
    own_.reset();
    own_rot_.reset();
  }
}

void RobotPortPassivity::restart(const Eigen::Vector3d& x_md) {
  x_cmd_ = x_md;
  x_md_prev_ = x_md;
  started_ = true;
}

RobotPortTick RobotPortPassivity::update(const Eigen::Vector3d& x_md, const Eigen::Vector3d& v_md,
                                         const Eigen::Vector3d& f_e, double dt) {
  if (!started_) restart(x_md);
  RobotPortTick tick;
  const Eigen::Array3d budget = own_.available(peer_.credited());
  Eigen::Array3d step = Eigen::Array3d::Zero();
  // Fast drift closure only in free space, once the operator's target is back out of the last
  // contact (on the side its force pushed toward): a tool that bounced off a surface while the
  // operator still presses into it must not be thrown back at it.
  const bool in_contact = f_e.norm() >= settings_.drift_contact_force_n;
  if (in_contact) {
    last_contact_normal_ = f_e.normalized();
    last_contact_target_ = x_cmd_;
  }
  const bool fast = !in_contact && (x_md - last_contact_target_).dot(last_contact_normal_) >= 0.0;
  for (int i = 0; i < kEnergyAxes; ++i) {
    // The operator's own motion first: its energy into the environment, -F dx when positive, is
    // held to the budget by shrinking dx (admittance: the applied target slows against F).
    const double nominal = x_md(i) - x_md_prev_(i);
    double dx = nominal;
    const double cost = -f_e(i) * dx;
    double scale = 1.0;
    if (cost > budget(i)) {
      scale = budget(i) / cost;
      dx *= scale;
      tick.limited = true;
    }
    // Then the drift toward the operator's target, from what is left (free along F).
    const double drift = x_md(i) - (x_cmd_(i) + dx);
    double dc = 0.0;
    if (std::abs(drift) > settings_.drift_deadband_m) {
      const double limit =
          (fast ? settings_.drift_free_max_speed_m_s : settings_.drift_max_speed_m_s) * dt;
      const double gain = fast ? settings_.drift_free_gain_per_s : settings_.drift_gain_per_s;
      dc = std::clamp(gain * drift * dt, -limit, limit);
    }
    const double cost_dc = -f_e(i) * dc;
    double mu = 1.0;
    if (cost_dc > 0.0) {
      // max(0, -F dx - mu F dc) <= budget, and -F dx <= budget already.
      mu = std::clamp((budget(i) + f_e(i) * dx) / cost_dc, 0.0, 1.0);
    }
    step(i) = dx + mu * dc;
    tick.v(i) = scale * v_md(i) + (dt > 0 ? mu * dc / dt : 0.0);
  }
  own_.add(f_e.array() * step, peer_.credited());
  x_cmd_ += step.matrix();
  x_md_prev_ = x_md;
  tick.x = x_cmd_;
  tick.drift = x_md - x_cmd_;
  return tick;
}

RobotRotationTick RobotPortPassivity::updateRotation(const Eigen::Matrix3d& R_md,
                                                     const Eigen::Vector3d& omega_md,
                                                     const Eigen::Vector3d& tau_e, double dt) {
  if (!rotation_started_) {
    R_cmd_ = R_md;
    R_md_prev_ = R_md;
    rotation_started_ = true;
  }
  RobotRotationTick tick;
  const Eigen::Array3d budget = own_rot_.available(peer_.creditedRotation());
  const bool in_contact = tau_e.norm() >= settings_.drift_contact_torque_nm;
  // The operator's rotation this tick and the drift left after it, as rotation vectors of F_w.
  const Eigen::Vector3d nominal = so3Log(R_md * R_md_prev_.transpose());
  Eigen::Vector3d step = Eigen::Vector3d::Zero();
  for (int i = 0; i < kEnergyAxes; ++i) {
    double dtheta = nominal(i);
    double scale = 1.0;
    const double cost = -tau_e(i) * dtheta;
    if (cost > budget(i)) {
      scale = budget(i) / cost;
      dtheta *= scale;
      tick.limited = true;
    }
    step(i) = dtheta;
    tick.omega(i) = scale * omega_md(i);
  }
  const Eigen::Vector3d drift = so3Log(R_md * (so3Exp(step) * R_cmd_).transpose());
  const double limit = (in_contact ? settings_.drift_max_angular_speed_rad_s
                                   : settings_.drift_free_max_angular_speed_rad_s) *
                       dt;
  const double gain = in_contact ? settings_.drift_gain_per_s : settings_.drift_free_gain_per_s;
  for (int i = 0; i < kEnergyAxes; ++i) {
    if (std::abs(drift(i)) <= settings_.drift_deadband_rad) continue;
    const double dc = std::clamp(gain * drift(i) * dt, -limit, limit);
    const double cost_dc = -tau_e(i) * dc;
    double mu = 1.0;
    if (cost_dc > 0.0) {
      mu = std::clamp((budget(i) + tau_e(i) * step(i)) / cost_dc, 0.0, 1.0);
    }
    step(i) += mu * dc;
    if (dt > 0) tick.omega(i) += mu * dc / dt;
  }
  own_rot_.add(tau_e.array() * step.array(), peer_.creditedRotation());
  R_cmd_ = so3Exp(step) * R_cmd_;
  R_md_prev_ = R_md;
  tick.R = R_cmd_;
  tick.drift = so3Log(R_md * R_cmd_.transpose());
  return tick;
}

EnergyPacket RobotPortPassivity::packet() const {
  return packetOf(own_, own_rot_, peer_);
}

// ---- operator side ----

OperatorPortPassivity::OperatorPortPassivity(const TwoPortSettings& settings, std::uint64_t session,
                                             double robot_per_hand_damping,
                                             double robot_per_hand_rotation_damping)
    : settings_((settings.validate(), settings)),
      arm_damping_(settings.arm_damping_ns_per_m * robot_per_hand_damping),
      damper_(settings.damping_ns_per_m * robot_per_hand_damping),
      rotation_damper_(settings.rotation_damping_nms_per_rad * robot_per_hand_rotation_damping),
      own_(settings.reserve_j, settings.margin_cap_j),
      own_rot_(settings.reserve_j),
      peer_(session, settings.max_energy_rate_w) {
  if (!(robot_per_hand_damping >= 0) || !std::isfinite(robot_per_hand_damping) ||
      !(robot_per_hand_rotation_damping >= 0) || !std::isfinite(robot_per_hand_rotation_damping)) {
    throw std::invalid_argument("passivity: the arm's damping conversion must be >= 0");
  }
}

void OperatorPortPassivity::receive(const EnergyPacket& packet, TimeNs now) {
  if (peer_.receive(packet, now) == EnergyCredit::kNewPeer) {
    own_.reset();
    own_rot_.reset();
  }
}

Eigen::Array3d OperatorPortPassivity::armMargin(const Eigen::Vector3d& v, double dt) {
  if (!(dt > 0)) return Eigen::Array3d::Zero();
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * settings_.voluntary_band_hz * dt);
  v_intended_ += alpha * (v - v_intended_);
  const Eigen::Array3d deviation = (v - v_intended_).array();
  return arm_damping_ * deviation.square() * dt;
}

Eigen::Vector3d OperatorPortPassivity::update(const Eigen::Vector3d& f_wanted,
                                              const Eigen::Vector3d& dx_d, double dt,
                                              bool hand_on) {
  const Eigen::Vector3d v = dt > 0 ? Eigen::Vector3d(dx_d / dt) : Eigen::Vector3d::Zero();
  const Eigen::Array3d margin = armMargin(v, dt);
  if (hand_on && arm_damping_ > 0) own_.addMargin(margin, peer_.credited());
  const Eigen::Array3d budget = own_.available(peer_.credited());
  bool limited = false;
  const Eigen::Vector3d f =
      impedanceStep(settings_, damper_, budget, f_wanted, dx_d, dt, scale_, limited);
  own_.add(-f.array() * dx_d.array(), peer_.credited());
  if (limited) ++limited_ticks_;
  return f;
}

Eigen::Vector3d OperatorPortPassivity::updateRotation(const Eigen::Vector3d& tau_wanted,
                                                      const Eigen::Vector3d& dtheta_d, double dt) {
  const Eigen::Array3d budget = own_rot_.available(peer_.creditedRotation());
  bool limited = false;
  const Eigen::Vector3d tau = impedanceStep(settings_, rotation_damper_, budget, tau_wanted,
                                            dtheta_d, dt, rotation_scale_, limited);
  own_rot_.add(-tau.array() * dtheta_d.array(), peer_.creditedRotation());
  if (limited) ++rotation_limited_ticks_;
  return tau;
}

EnergyPacket OperatorPortPassivity::packet() const {
  return packetOf(own_, own_rot_, peer_);
}

}  // namespace tether
