#include "protocol/validation.hpp"

#include <cmath>

namespace tether {
namespace {

/// Accumulates the first failing verdict over a sample's numbers: NaN beats Inf beats bounds, so
/// the reason does not depend on the order of the fields.
class ContentCheck {
 public:
  void finite(const double* v, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      if (std::isnan(v[i]))
        nan_ = true;
      else if (std::isinf(v[i]))
        inf_ = true;
    }
  }
  void finite(double v) { finite(&v, 1); }
  /// Euclidean norm of v[0..n) at most max.
  void norm(const double* v, std::size_t n, double max) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += v[i] * v[i];
    if (!(std::sqrt(s) <= max)) bounds_ = true;
  }
  /// Every |v[i]| at most max.
  void each(const double* v, std::size_t n, double max) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!(std::abs(v[i]) <= max)) bounds_ = true;
    }
  }
  void unitQuaternion(const double* q, double tolerance) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(n - 1.0) <= tolerance)) bounds_ = true;
  }
  void require(bool ok) { bounds_ = bounds_ || !ok; }
  /// Every v[i] in [0, max] (cumulative energies).
  void nonNegative(const double* v, std::size_t n, double max) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!(v[i] >= 0.0 && v[i] <= max)) bounds_ = true;
    }
  }

  std::optional<RejectReason> verdict() const {
    if (nan_) return RejectReason::kNotANumber;
    if (inf_) return RejectReason::kInfinite;
    if (bounds_) return RejectReason::kOutOfBounds;
    return std::nullopt;
  }
  bool finiteSoFar() const { return !nan_ && !inf_; }

 private:
  bool nan_ = false;
  bool inf_ = false;
  bool bounds_ = false;
};

void checkPose(ContentCheck& c, const tether_Pose& pose, double max_position, double tolerance) {
  c.finite(pose.position, 3);
  c.finite(pose.orientation, 4);
  if (!c.finiteSoFar()) return;
  c.norm(pose.position, 3, max_position);
  c.unitQuaternion(pose.orientation, tolerance);
}

std::size_t usedJoints(ContentCheck& c, std::uint32_t num_joints) {
  c.require(num_joints <= tether_MAX_JOINTS);
  return num_joints <= tether_MAX_JOINTS ? num_joints : 0;
}

}  // namespace

const char* rejectReasonName(RejectReason reason) {
  switch (reason) {
    case RejectReason::kNotANumber:
      return "not_a_number";
    case RejectReason::kInfinite:
      return "infinite";
    case RejectReason::kOutOfBounds:
      return "out_of_bounds";
    case RejectReason::kStale:
      return "stale";
    case RejectReason::kFuture:
      return "future";
    case RejectReason::kDuplicate:
      return "duplicate";
    case RejectReason::kReordered:
      return "reordered";
  }
  return "unknown";
}

std::uint64_t RejectCounts::total() const {
  std::uint64_t n = 0;
  for (std::uint64_t c : count) n += c;
  return n;
}

void RejectCounts::toWire(tether_RejectCounters& out) const {
  out.not_a_number = (*this)[RejectReason::kNotANumber];
  out.infinite = (*this)[RejectReason::kInfinite];
  out.out_of_bounds = (*this)[RejectReason::kOutOfBounds];
  out.stale = (*this)[RejectReason::kStale];
  out.future = (*this)[RejectReason::kFuture];
  out.duplicate = (*this)[RejectReason::kDuplicate];
  out.reordered = (*this)[RejectReason::kReordered];
}

std::optional<RejectReason> checkContent(const tether_TeleopTarget& m, const TargetLimits& limits) {
  ContentCheck c;
  c.finite(m.x_d, 3);
  c.finite(m.v_d, 3);
  if (m.has_orientation) {
    c.finite(m.orientation_d, 4);
    c.finite(m.omega_d, 3);
  }
  if (m.has_acceleration) c.finite(m.a_d, 3);
  c.finite(m.energy_in, 3);
  c.finite(m.energy_out, 3);
  if (!c.finiteSoFar()) return c.verdict();
  c.nonNegative(m.energy_in, 3, limits.max_energy_j);
  c.nonNegative(m.energy_out, 3, limits.max_energy_j);
  c.require(m.frame == tether_FRAME_WORLD || m.frame == tether_FRAME_ROBOT_YAW);
  c.norm(m.x_d, 3, limits.max_position_m);
  c.norm(m.v_d, 3, limits.max_velocity_mps);
  if (m.has_orientation) {
    c.unitQuaternion(m.orientation_d, limits.quaternion_norm_tolerance);
    c.norm(m.omega_d, 3, limits.max_angular_velocity_radps);
  }
  if (m.has_acceleration) c.norm(m.a_d, 3, limits.max_acceleration_mps2);
  return c.verdict();
}

std::optional<RejectReason> checkContent(const tether_WrenchFeedback& m,
                                         const WrenchLimits& limits) {
  ContentCheck c;
  c.finite(m.force_world, 3);
  c.finite(m.torque_world, 3);
  c.finite(m.energy_in, 3);
  c.finite(m.energy_out, 3);
  c.finite(m.target_drift, 3);
  if (!c.finiteSoFar()) return c.verdict();
  c.nonNegative(m.energy_in, 3, limits.max_energy_j);
  c.nonNegative(m.energy_out, 3, limits.max_energy_j);
  c.norm(m.target_drift, 3, limits.max_drift_m);
  c.norm(m.force_world, 3, limits.max_force_n);
  c.norm(m.torque_world, 3, limits.max_torque_nm);
  return c.verdict();
}

std::optional<RejectReason> checkContent(const tether_RobotStatus& m, const StatusLimits& limits) {
  ContentCheck c;
  c.finite(m.mpc_rate_hz);
  c.finite(m.mpc_solve_time_s);
  c.finite(m.policy_age_s);
  checkPose(c, m.ee_pose_world, limits.max_position_m, limits.quaternion_norm_tolerance);
  checkPose(c, m.base_pose_world, limits.max_position_m, limits.quaternion_norm_tolerance);
  c.require(m.mode >= tether_ROBOT_MODE_RUNNING && m.mode <= tether_ROBOT_MODE_FAULT);
  c.require(m.controller_mode >= tether_CONTROLLER_BASELINE &&
            m.controller_mode <= tether_CONTROLLER_ORACLE);
  return c.verdict();
}

std::optional<RejectReason> checkContent(const tether_RobotState& m,
                                         const RobotStateLimits& limits) {
  ContentCheck c;
  const std::size_t n = usedJoints(c, m.num_joints);
  c.finite(m.q, n);
  c.finite(m.dq, n);
  c.finite(m.tau, n);
  c.finite(m.base_twist_world, 6);
  c.finite(m.ft_force_world, 3);
  c.finite(m.ft_torque_world, 3);
  checkPose(c, m.base_pose_world, 1e6, 1e-3);
  if (!c.finiteSoFar()) return c.verdict();
  c.each(m.q, n, limits.max_abs_position);
  c.each(m.dq, n, limits.max_abs_velocity);
  c.each(m.tau, n, limits.max_abs_torque_nm);
  return c.verdict();
}

std::optional<RejectReason> checkContent(const tether_JointCommand& m,
                                         const JointCommandLimits& limits) {
  ContentCheck c;
  const std::size_t n = usedJoints(c, m.num_joints);
  c.finite(m.tau_ff, n);
  c.finite(m.q_ref, n);
  c.finite(m.dq_ref, n);
  c.finite(m.kp, n);
  c.finite(m.kd, n);
  if (!c.finiteSoFar()) return c.verdict();
  c.each(m.tau_ff, n, limits.max_abs_torque_nm);
  c.each(m.q_ref, n, limits.max_abs_position);
  c.each(m.dq_ref, n, limits.max_abs_velocity);
  c.each(m.kp, n, limits.max_gain);
  c.each(m.kd, n, limits.max_gain);
  for (std::size_t i = 0; i < n; ++i) c.require(m.kp[i] >= 0.0 && m.kd[i] >= 0.0);
  return c.verdict();
}

SampleGate::SampleGate(std::string stream, FreshnessLimits freshness, TimeNs log_interval)
    : stream_(std::move(stream)),
      freshness_(freshness),
      throttle_(log_interval),
      restart_throttle_(log_interval) {}

std::optional<RejectReason> SampleGate::check(std::uint64_t seq, TimeNs stamp, TimeNs now,
                                              std::optional<RejectReason> content) {
  // A stamp beyond +-2^60 ns (36 years) is no clock's reading, and the arithmetic below would
  // overflow on it.
  constexpr TimeNs kMaxAbsStamp = TimeNs{1} << 60;
  const bool stamp_in_range = stamp >= -kMaxAbsStamp && stamp <= kMaxAbsStamp;
  if (!content && !stamp_in_range) content = RejectReason::kOutOfBounds;
  judged_age_ = stamp_in_range ? now - stamp : 0;
  by_arrival_ = false;
  if (content) return reject(*content, seq, stamp, now);
  if (const auto stale_or_future = freshness(stamp, now)) {
    return reject(*stale_or_future, seq, stamp, now);
  }
  if (const auto bad_sequence = sequence(seq, stamp, now)) return bad_sequence;
  ++accepted_;
  return std::nullopt;
}

std::optional<RejectReason> SampleGate::sequence(std::uint64_t seq, TimeNs stamp, TimeNs now) {
  const bool in_hold_off = restarted_ && now - last_restart_ < kRestartHoldOff;
  if (!in_hold_off) sequence_.forgetBeforeRestart();
  const SequenceTracker::Result r = sequence_.classify(seq);
  switch (r.kind) {
    case SequenceTracker::Kind::kDuplicate:
      return reject(RejectReason::kDuplicate, seq, stamp, now);
    case SequenceTracker::Kind::kLate:
      sequence_.record(seq, r);
      return reject(RejectReason::kReordered, seq, stamp, now);
    case SequenceTracker::Kind::kRestart:
      break;
    default:
      sequence_.record(seq, r);
      return std::nullopt;
  }
  const std::uint64_t highest = sequence_.highest();
  if (in_hold_off && sequence_.continuesBeforeRestart(seq)) {
    sequence_.resumeBeforeRestart(seq);
    ++restarts_revoked_;
    if (restart_throttle_.allow(now)) {
      spdlog::warn(
          "{}: seq {} continues the numbering from before the restart to {}: back to it (that "
          "restart was another sender's; {} revoked, {} refused in total)",
          stream_, seq, highest, restarts_revoked_, restarts_refused_);
    }
    return std::nullopt;
  }
  if (in_hold_off) {
    ++restarts_refused_;
    if (restart_throttle_.allow(now)) {
      spdlog::warn(
          "{}: seq {} after {} would restart the numbering {:.3f} s after the last restart "
          "(hold-off {:.1f} s): rejected; {} restarts refused in total, {} lines not logged",
          stream_, seq, highest, nsToSeconds(now - last_restart_), nsToSeconds(kRestartHoldOff),
          restarts_refused_, restart_throttle_.suppressed());
    }
    return reject(r.forward ? RejectReason::kOutOfBounds : RejectReason::kReordered, seq, stamp,
                  now);
  }
  sequence_.record(seq, r);
  ++restarts_;
  restarted_ = true;
  last_restart_ = now;
  if (peer_clock_ != nullptr) peer_clock_->reset();
  if (restart_throttle_.allow(now)) {
    spdlog::info("{}: seq {} after {}: the sender restarted its numbering ({} restarts)", stream_,
                 seq, highest, restarts_);
  }
  return std::nullopt;
}

std::optional<RejectReason> SampleGate::freshness(TimeNs stamp, TimeNs now) {
  if (peer_clock_ == nullptr) {
    local_stamp_ = stamp;
    if (now - stamp > freshness_.max_age) return RejectReason::kStale;
    if (stamp - now > freshness_.max_future) return RejectReason::kFuture;
    return std::nullopt;
  }
  const StampJudgement j = peer_clock_->judge(stamp, now, freshness_);
  local_stamp_ = j.local_stamp;
  judged_age_ = j.age;
  by_arrival_ = j.base == TimeBase::kByArrival;
  switch (j.verdict) {
    case StampJudgement::Verdict::kStale:
      return RejectReason::kStale;
    case StampJudgement::Verdict::kFuture:
      return RejectReason::kFuture;
    case StampJudgement::Verdict::kFresh:
      break;
  }
  return std::nullopt;
}

std::optional<RejectReason> SampleGate::reject(RejectReason reason, std::uint64_t seq, TimeNs stamp,
                                               TimeNs now) {
  ++rejects_.count[static_cast<std::size_t>(reason)];
  if (throttle_.allow(now)) {
    spdlog::warn(
        "{}: rejected sample seq {} ({}, stamp {:.6f} s, age {:.6f} s{}); {} rejected in total, "
        "{} not logged since the last message",
        stream_, seq, rejectReasonName(reason), nsToSeconds(stamp), nsToSeconds(judged_age_),
        by_arrival_ ? " beyond the fastest arrival, clocks not synchronised" : "", rejects_.total(),
        throttle_.suppressed());
  }
  return reason;
}

}  // namespace tether
