#pragma once
// Two-port time-domain passivity (TDPA) of Tether's position-force channel: the operator sends the
// target x_d (a flow), the robot returns the measured wrench (an effort). The delayed channel
// between the two ports is kept passive by bookkeeping alone, whatever the delay, jitter or loss.
//
// Ports, per axis i of F_w, power positive into the channel:
//   operator (M):  P_m = -F_c . dx_d / dt   F_c the force rendered on the hand (robot newtons, F_w)
//   robot    (S):  P_s = +F_e . dx_cmd / dt F_e the measured contact force, x_cmd the applied
//   target
// and per rotational axis alike, with the torque about the tool point and the orientation
// target's rotation (rotation vectors of F_w): P_m = -tau_c . dtheta_d / dt, P_s = +tau_e .
// dtheta_cmd / dt. The rotational axes are three more axes of the same bookkeeping (their own
// counters, budgets and controllers: a rotational damper at the hand, a slowed orientation target
// at the robot); with no torque and no rotation they hold zero and change nothing.
// Each port observes its input energy E_in and output energy E_out (non-decreasing, cumulative)
// and sends E_in in every packet; the receiver keeps the largest total received, so a lost packet
// costs nothing (the next one restates it) and a reordered or duplicated one changes nothing.
// Each flow is held to its own condition:
//   robot:    E_out^S <= E_in^M received   (the robot puts into the environment at most what the
//                                           operator put in: admittance-type PC on dx_cmd)
//   operator: E_out^M <= E_in^S received   (the hand gets back at most what the environment gave:
//                                           impedance-type PC on F_c)
// Adding them, the channel never creates energy beyond the ports' reserves and what the
// operator's arm is known to dissipate (PortEnergy's margin). Energy the environment stored and
// gives back (a compressed contact released) is E_in^S, so it reaches the hand once it has crossed.
//
// What each controller does when it must act is chosen to cost the operator least: the operator
// side never fades a force (a force held still releases nothing); it damps the hand as its budget
// runs low and cuts an axis's force only for a tick that would release more than it has. The
// robot side slows the applied target against the force.
//
// Pairing: each end has its own session id; a packet carries its sender's session, the peer's
// session its counters pair with, and the counters. An end credits energy only from packets that
// pair with its own session, and restarts its counters when its peer's session changes, so a
// restarted or new peer never inherits the old one's budget.
//
// The robot's controller makes its applied target lag the operator's (drift). It is compensated
// when energy allows: a velocity toward the operator's target (gain, speed cap), paid only from
// the surplus E_in^M - E_out^S left after the operator's own motion, free when it moves along the
// measured force; gently while in contact, faster in free space once the operator's target is
// back out of the last contact.

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "protocol/idl/tether.h"

namespace tether {

/// Axes of each half of the bookkeeping: x, y, z of F_w (the translational wrench and target; the
/// rotational half has as many).
constexpr int kEnergyAxes = 3;

/// How the teleoperation loop keeps contact passive.
enum class PassivityLayer {
  kOff,      // nothing (the paper's experiments)
  kOnePort,  // the device port's energy bounding only (operator_station/teleop/force_rendering)
  kTwoPort   // the two-port TDPA of this file, both ends
};
const char* toString(PassivityLayer layer);
/// "off", "one_port" or "two_port"; throws std::invalid_argument naming the choices.
PassivityLayer parsePassivityLayer(const std::string& name);

/// A port's passivity observer: cumulative input and output energy per axis [J], and the split
/// of the input into what is advertised to the peer and what the port keeps for itself.
///
/// The reserve: a port starts with `reserve` joules per axis of its own and keeps its own input
/// energy, while what it may release is below the reserve, instead of advertising it. Energy the
/// environment lends and takes back at the same port (a tool's inertia accelerated then stopped,
/// the hand's own press and give in a steady push) is then used there, rather than sent to the
/// peer while this port starves. Every joule of input is advertised or kept, never both, so the
/// channel releases at most what came in plus the two ports' initial reserves (per axis, per
/// pairing) plus what the terminations are known to dissipate (the margin, below).
///
/// The margin: energy a passive termination of this port certainly dissipated (the operator's
/// arm, OperatorPortPassivity), credited to this port alone and never advertised: the channel may
/// create it because the termination absorbs it. It is held to `margin_cap` of available energy.
class PortEnergy {
 public:
  explicit PortEnergy(double reserve_j = 0.0, double margin_cap_j = 0.0)
      : reserve_(reserve_j), margin_cap_(margin_cap_j) {}
  /// This tick's energy into the channel per axis (> 0 in, < 0 out); credited: the peer's
  /// advertised input received so far.
  void add(const Eigen::Array3d& energy, const Eigen::Array3d& credited);
  /// Energy the termination dissipated this tick (>= 0 per axis), up to the margin cap.
  void addMargin(const Eigen::Array3d& dissipated, const Eigen::Array3d& credited);
  void reset();
  /// What this port may still release per axis: credited + kept + margin + reserve - out (>= 0).
  Eigen::Array3d available(const Eigen::Array3d& credited) const;
  const Eigen::Array3d& in() const { return in_; }
  const Eigen::Array3d& out() const { return out_; }
  const Eigen::Array3d& advertised() const { return advertised_; }
  const Eigen::Array3d& kept() const { return kept_; }
  const Eigen::Array3d& margin() const { return margin_; }
  double reserve() const { return reserve_; }

 private:
  Eigen::Array3d level(const Eigen::Array3d& credited) const {
    return credited + kept_ + margin_ + reserve_ - out_;
  }
  double reserve_;
  double margin_cap_;
  Eigen::Array3d in_ = Eigen::Array3d::Zero();
  Eigen::Array3d out_ = Eigen::Array3d::Zero();
  Eigen::Array3d advertised_ = Eigen::Array3d::Zero();
  Eigen::Array3d kept_ = Eigen::Array3d::Zero();
  Eigen::Array3d margin_ = Eigen::Array3d::Zero();
};

/// The energy fields of one packet.
struct EnergyPacket {
  std::uint64_t session = 0;         // the sender's session id
  std::uint64_t paired_session = 0;  // the receiver's session the counters pair with (0: none)
  std::array<double, kEnergyAxes> energy_in{};      // the sender's advertised input energy [J]
  std::array<double, kEnergyAxes> energy_out{};     // its cumulative output energy (telemetry)
  std::array<double, kEnergyAxes> energy_rot_in{};  // the same per rotational axis
  std::array<double, kEnergyAxes> energy_rot_out{};
};

/// What receive() did with a packet.
enum class EnergyCredit {
  kCredited,  // counted (possibly nothing new: an older or duplicated packet)
  kCapped,    // counted, its growth limited by the rate cap
  kNewPeer,   // a new peer session: the pairing restarted (own counters too)
  kUnpaired,  // the peer's counters do not pair with this end's session yet: not counted
  kMalformed  // non-finite or negative energy: not counted
};

/// The peer's input energy as credited at this end, and the pairing of the two sessions.
class PeerEnergy {
 public:
  /// own_session: this end's session id (non-zero). max_rate_w: per axis, the fastest the credit
  /// may grow [W] (a wrong or hostile peer's claims reach the budget no faster than this).
  PeerEnergy(std::uint64_t own_session, double max_rate_w);

  /// A received packet at time now. kNewPeer means the caller must restart its own counters.
  EnergyCredit receive(const EnergyPacket& packet, TimeNs now);

  std::uint64_t ownSession() const { return own_session_; }
  std::uint64_t peerSession() const { return peer_session_; }
  const Eigen::Array3d& credited() const { return credited_; }
  const Eigen::Array3d& creditedRotation() const { return credited_rot_; }
  std::uint64_t capped() const { return capped_; }
  std::uint64_t malformed() const { return malformed_; }
  std::uint64_t peerChanges() const { return peer_changes_; }

 private:
  std::uint64_t own_session_;
  double max_rate_w_;
  std::uint64_t peer_session_ = 0;
  Eigen::Array3d credited_ = Eigen::Array3d::Zero();
  Eigen::Array3d credited_rot_ = Eigen::Array3d::Zero();
  TimeNs last_credit_ = 0;
  std::uint64_t capped_ = 0, malformed_ = 0, peer_changes_ = 0;
};

/// A session id for an end: non-zero, from the system's entropy (the ids need only differ).
std::uint64_t newEnergySession();

struct TwoPortSettings {
  double max_energy_rate_w = 200.0;  // credit growth cap per axis
  // PortEnergy's reserve per axis. The robot's (robotTwoPortDefaults()) is larger: a strike spends
  // the robot's budget before the operator's answer to it can arrive.
  double reserve_j = 0.05;
  // Operator side: after the controller cut the force, it grows back at most this much of the
  // wanted force per second (less force is always passive); 1000: within a tick.
  double force_recovery_per_s = 1000.0;
  // Operator side: the force fades while its budget is below this many seconds of its current
  // release (the budget then runs down exponentially instead of cutting the force at once).
  // 0: no fading, so a force held steadily is never faded.
  double force_fade_s = 0.0;
  // Operator side: the operator's arm as the passive termination it is. Its damping at the handle
  // dissipates at least arm_damping_ns_per_m x (hand speed)^2 of every motion it does not intend;
  // motion below voluntary_band_hz is taken as intended (no credit). That energy is credited to
  // this port (never advertised), held to margin_cap_j available. 0: no credit.
  double arm_damping_ns_per_m = 3.0;
  double voluntary_band_hz = 2.0;
  double margin_cap_j = 0.1;
  // Operator side: before any cut, a damper on the hand's motion (N s/m at the handle, at most
  // the device's own damping limit) engages as the budget falls below damping_level_j: none at
  // or above it, all of it at 0. It dissipates what the delayed loop would otherwise create,
  // and leaves a force held still untouched; the cut stays as the last resort.
  double damping_ns_per_m = 20.0;
  double damping_level_j = 0.025;
  // Robot side: drift compensation toward the operator's target: gently while the robot pushes
  // on something (|F_e| >= drift_contact_force_n: it costs energy and moves the contact) or
  // toward where it last did, and faster in free space away from it, where it is free.
  double drift_gain_per_s = 5.0;
  double drift_max_speed_m_s = 0.05;
  double drift_free_gain_per_s = 10.0;
  double drift_free_max_speed_m_s = 0.2;
  double drift_contact_force_n = 3.0;  // above the tool's own inertial residue
  double drift_deadband_m = 0.0002;
  // The rotational axes. Operator side: the damper on the hand's rotation (N m s/rad at the
  // handle), engaged like the translational one below damping_level_j. Robot side: the orientation
  // target's drift closes at drift_gain_per_s (drift_free_gain_per_s out of contact), at most this
  // fast; in contact while |tau_e| >= drift_contact_torque_nm.
  double rotation_damping_nms_per_rad = 0.05;
  double drift_max_angular_speed_rad_s = 0.2;
  double drift_free_max_angular_speed_rad_s = 1.0;
  double drift_contact_torque_nm = 0.05;
  double drift_deadband_rad = 0.002;
  void validate() const;  // throws std::invalid_argument naming the setting
};
/// The robot side's defaults: a reserve of 0.5 J per axis.
TwoPortSettings robotTwoPortDefaults();

class ConfigNode;
/// The passivity map's layer: `layer: off | one_port | two_port`, or the older `enabled: true`
/// (one_port) / false (off); off when neither is given. A ConfigError names a bad value.
PassivityLayer readPassivityLayer(const ConfigNode& node);
/// Which end reads its two-port keys (each reads only its own, so a key in the wrong file is an
/// unknown key): the operator max_energy_rate_w and force_recovery_per_s, the robot
/// max_energy_rate_w and drift_*.
enum class TwoPortEnd { kOperator, kRobot };
TwoPortSettings readTwoPortSettings(const ConfigNode& node, TwoPortEnd end,
                                    TwoPortSettings defaults = {});

/// What the robot's passivity controller did this tick on the orientation target.
struct RobotRotationTick {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // the orientation to apply (F_w)
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();  // Log(R_operator R_applied'), after the tick
  bool limited = false;                             // the operator's rotation was cut
};

/// What the robot's passivity controller did this tick.
struct RobotPortTick {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  // the target to apply (F_w)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();  // operator's target - applied, after the tick
  bool limited = false;                             // the operator's motion was cut
};

/// The robot side (S): the admittance-type passivity controller on the target the robot follows,
/// with drift compensation. F_e is the contact force the robot measures and sends.
class RobotPortPassivity {
 public:
  RobotPortPassivity(const TwoPortSettings& settings, std::uint64_t session);

  /// A target packet's energy fields at time now (the inbox's accepted samples).
  void receive(const EnergyPacket& packet, TimeNs now);
  /// The applied target restarts at x_md (the first target, after a hold): no motion, no energy.
  void restart(const Eigen::Vector3d& x_md);
  /// The robot stopped following (a hold): the next update() and updateRotation() restart at
  /// their targets.
  void stop() {
    started_ = false;
    rotation_started_ = false;
  }
  /// One tick of length dt: the operator's (governed) target x_md, v_md and the measured contact
  /// force f_e (F_w), the one this tick's wrench carries.
  RobotPortTick update(const Eigen::Vector3d& x_md, const Eigen::Vector3d& v_md,
                       const Eigen::Vector3d& f_e, double dt);
  /// The rotational axes of one tick: the operator's orientation target R_md, omega_md and the
  /// measured contact torque about the tool point tau_e (F_w). The applied orientation turns
  /// against tau_e no more than the operator's input allows, as update() moves the position.
  RobotRotationTick updateRotation(const Eigen::Matrix3d& R_md, const Eigen::Vector3d& omega_md,
                                   const Eigen::Vector3d& tau_e, double dt);
  /// The energy fields this end sends.
  EnergyPacket packet() const;

  const PortEnergy& energy() const { return own_; }
  const PortEnergy& rotationEnergy() const { return own_rot_; }
  const PeerEnergy& peer() const { return peer_; }
  const Eigen::Vector3d& appliedTarget() const { return x_cmd_; }

 private:
  TwoPortSettings settings_;
  PortEnergy own_;
  PortEnergy own_rot_;
  PeerEnergy peer_;
  bool started_ = false;
  bool rotation_started_ = false;
  Eigen::Matrix3d R_cmd_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_md_prev_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d x_cmd_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_md_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_contact_normal_ = Eigen::Vector3d::Zero();  // F_e's direction, unit
  Eigen::Vector3d last_contact_target_ = Eigen::Vector3d::Zero();  // x_cmd then
};

/// The operator side (M): the impedance-type passivity controller on the force rendered.
class OperatorPortPassivity {
 public:
  /// robot_per_hand_damping: the arm's damping in the port's units per N s/m at the handle,
  /// 1 / (position scale x force scale): the port's flow is the target (robot metres), its effort
  /// the force in robot newtons. robot_per_hand_rotation_damping likewise for the rotational
  /// axes, 1 / torque scale (the orientation target turns as the handle does).
  OperatorPortPassivity(const TwoPortSettings& settings, std::uint64_t session,
                        double robot_per_hand_damping = 0.0,
                        double robot_per_hand_rotation_damping = 0.0);

  /// A wrench packet's energy fields at time now.
  void receive(const EnergyPacket& packet, TimeNs now);
  /// One tick of length dt: the force the renderer wants on the hand f_wanted (robot newtons, F_w)
  /// and the target's motion since the last tick dx_d (F_w); hand_on: the operator holds the
  /// handle (the arm's margin counts only then). Returns the force to render.
  Eigen::Vector3d update(const Eigen::Vector3d& f_wanted, const Eigen::Vector3d& dx_d, double dt,
                         bool hand_on = false);
  /// The rotational axes of one tick: the torque the renderer wants about the tool point
  /// tau_wanted (robot newton metres, F_w) and the orientation target's rotation since the last
  /// tick dtheta_d (a rotation vector, F_w). Returns the torque to render. No arm margin is
  /// credited on these axes.
  Eigen::Vector3d updateRotation(const Eigen::Vector3d& tau_wanted, const Eigen::Vector3d& dtheta_d,
                                 double dt);
  /// The energy fields this end sends.
  EnergyPacket packet() const;

  const PortEnergy& energy() const { return own_; }
  const PortEnergy& rotationEnergy() const { return own_rot_; }
  const PeerEnergy& peer() const { return peer_; }
  std::uint64_t limitedTicks() const { return limited_ticks_; }
  std::uint64_t rotationLimitedTicks() const { return rotation_limited_ticks_; }

 private:
  /// The arm's certain dissipation this tick per axis at hand velocity v (port units):
  /// b |v - v_intended|^2 dt.
  Eigen::Array3d armMargin(const Eigen::Vector3d& v, double dt);

  TwoPortSettings settings_;
  double arm_damping_;      // in the port's units
  double damper_;           // the damper at the handle, in the port's units
  double rotation_damper_;  // the rotational one, in the port's units
  PortEnergy own_;
  PortEnergy own_rot_;
  PeerEnergy peer_;
  Eigen::Array3d scale_ = Eigen::Array3d::Ones();
  Eigen::Array3d rotation_scale_ = Eigen::Array3d::Ones();
  Eigen::Vector3d v_intended_ = Eigen::Vector3d::Zero();
  std::uint64_t limited_ticks_ = 0;
  std::uint64_t rotation_limited_ticks_ = 0;
};

/// The energy fields of a TeleopTarget or WrenchFeedback.
template <typename Message>
EnergyPacket energyPacketOf(const Message& m) {
  EnergyPacket p;
  p.session = m.energy_session;
  p.paired_session = m.energy_paired_session;
  for (std::size_t i = 0; i < kEnergyAxes; ++i) {
    p.energy_in[i] = m.energy_in[i];
    p.energy_out[i] = m.energy_out[i];
    p.energy_rot_in[i] = m.energy_rot_in[i];
    p.energy_rot_out[i] = m.energy_rot_out[i];
  }
  return p;
}
template <typename Message>
void putEnergyPacket(const EnergyPacket& p, Message& m) {
  m.energy_session = p.session;
  m.energy_paired_session = p.paired_session;
  for (std::size_t i = 0; i < kEnergyAxes; ++i) {
    m.energy_in[i] = p.energy_in[i];
    m.energy_out[i] = p.energy_out[i];
    m.energy_rot_in[i] = p.energy_rot_in[i];
    m.energy_rot_out[i] = p.energy_rot_out[i];
  }
}

}  // namespace tether
