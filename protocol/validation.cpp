#include "protocol/validation.hpp"

#include <cmath>

#include "protocol/state_codec.hpp"
#include "protocol/target_codec.hpp"
#include "protocol/wire_enum.hpp"

namespace tether {
namespace {

void checkPose(ContentCheck& c, const char* field, const tether_Pose& pose, double max_position,
               double tolerance) {
  c.finite(field, pose.position, 3);
  c.finite(field, pose.orientation, 4);
  if (!c.finiteSoFar()) return;
  c.norm(field, pose.position, 3, max_position);
  c.unitQuaternion(field, pose.orientation, tolerance);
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

std::string describe(const ContentError& error) {
  return std::string(rejectReasonName(error.reason)) + " in " + error.field;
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
  return reasonOf(check(m, limits));
}

std::optional<RejectReason> checkContent(const tether_WrenchFeedback& m,
                                         const WrenchLimits& limits) {
  ContentCheck c;
  c.finite("force_world", m.force_world, 3);
  c.finite("torque_world", m.torque_world, 3);
  c.finite("energy_in", m.energy_in, 3);
  c.finite("energy_out", m.energy_out, 3);
  c.finite("energy_rot_in", m.energy_rot_in, 3);
  c.finite("energy_rot_out", m.energy_rot_out, 3);
  c.finite("target_drift", m.target_drift, 3);
  if (!c.finiteSoFar()) return reasonOf(c.verdict());
  c.nonNegative("energy_in", m.energy_in, 3, limits.max_energy_j);
  c.nonNegative("energy_out", m.energy_out, 3, limits.max_energy_j);
  c.nonNegative("energy_rot_in", m.energy_rot_in, 3, limits.max_energy_j);
  c.nonNegative("energy_rot_out", m.energy_rot_out, 3, limits.max_energy_j);
  c.norm("target_drift", m.target_drift, 3, limits.max_drift_m);
  c.norm("force_world", m.force_world, 3, limits.max_force_n);
  c.norm("torque_world", m.torque_world, 3, limits.max_torque_nm);
  return reasonOf(c.verdict());
}

std::optional<RejectReason> checkContent(const tether_RobotStatus& m, const StatusLimits& limits) {
  ContentCheck c;
  c.finite("mpc_rate_hz", m.mpc_rate_hz);
  c.finite("mpc_solve_time_s", m.mpc_solve_time_s);
  c.finite("policy_age_s", m.policy_age_s);
  checkPose(c, "ee_pose_world", m.ee_pose_world, limits.max_position_m,
            limits.quaternion_norm_tolerance);
  checkPose(c, "base_pose_world", m.base_pose_world, limits.max_position_m,
            limits.quaternion_norm_tolerance);
  c.require("mode", wireEnumIn(m.mode, tether_ROBOT_MODE_RUNNING, tether_ROBOT_MODE_FAULT));
  c.require("controller_mode",
            wireEnumIn(m.controller_mode, tether_CONTROLLER_BASELINE, tether_CONTROLLER_ORACLE));
  return reasonOf(c.verdict());
}

std::optional<RejectReason> checkContent(const tether_RobotState& m,
                                         const RobotStateLimits& limits) {
  return reasonOf(check(m, limits));
}

std::optional<RejectReason> checkContent(const tether_JointCommand& m,
                                         const JointCommandLimits& limits) {
  return reasonOf(check(m, limits));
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

std::optional<RejectReason> SampleGate::checkDecoded(std::uint64_t seq, TimeNs stamp, TimeNs now,
                                                     const std::optional<ContentError>& content) {
  field_ = content ? content->field : nullptr;
  const std::optional<RejectReason> verdict = check(seq, stamp, now, reasonOf(content));
  field_ = nullptr;
  return verdict;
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
        "{}: rejected sample seq {} ({}{}{}, stamp {:.6f} s, age {:.6f} s{}); {} rejected in "
        "total, {} not logged since the last message",
        stream_, seq, rejectReasonName(reason), field_ != nullptr ? " in " : "",
        field_ != nullptr ? field_ : "", nsToSeconds(stamp), nsToSeconds(judged_age_),
        by_arrival_ ? " beyond the fastest arrival, clocks not synchronised" : "", rejects_.total(),
        throttle_.suppressed());
  }
  return reason;
}

}  // namespace tether
