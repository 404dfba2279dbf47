#pragma once
// Validation of every received sample: finite numbers, magnitudes within configured bounds, stamp
// neither in the future beyond a tolerance nor older than a staleness limit, sequence number moving
// forward. A rejected sample is counted by reason, logged at a bounded rate, and never acted on.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/clock.hpp"
#include "common/log.hpp"
#include "protocol/content_check.hpp"
#include "protocol/idl/tether.h"
#include "protocol/peer_clock.hpp"
#include "protocol/sequence_tracker.hpp"

namespace tether {

struct RejectCounts {
  std::array<std::uint64_t, kRejectReasonCount> count{};

  std::uint64_t operator[](RejectReason reason) const {
    return count[static_cast<std::size_t>(reason)];
  }
  std::uint64_t total() const;
  void toWire(tether_RejectCounters& out) const;
};

/// Freshness of a stamp in the receiver's clock: the stamp as it is when both ends read one clock
/// (lockstep, in-process), through the peer's clock estimate otherwise (protocol/peer_clock.hpp).
struct FreshnessLimits {
  TimeNs max_age = 200'000'000;   // older than this: stale
  TimeNs max_future = 5'000'000;  // ahead of the receiver by more than this: future
};

struct TargetLimits {
  double max_position_m = 20.0;   // |x_d| in F_w
  double max_velocity_mps = 5.0;  // |v_d|
  double max_angular_velocity_radps = 10.0;
  double max_acceleration_mps2 = 50.0;
  double quaternion_norm_tolerance = 1e-3;  // | |q| - 1 |
  double max_energy_j = 1e9;                // cumulative passivity energy per axis, >= 0
  double max_base_speed_mps = 2.0;          // |(v_x, v_y)| of the base command
  double max_base_yaw_rate_radps = 3.0;     // |yaw rate| of the base command
};

struct WrenchLimits {
  double max_force_n = 2000.0;
  double max_torque_nm = 500.0;
  double max_energy_j = 1e9;  // cumulative passivity energy per axis, >= 0
  double max_drift_m = 100.0;
};

struct StatusLimits {
  double max_position_m = 1000.0;
  double quaternion_norm_tolerance = 1e-3;
};

struct RobotStateLimits {
  double max_abs_position = 100.0;  // joints [rad] or [m]
  double max_abs_velocity = 100.0;
  double max_abs_torque_nm = 2000.0;
};

struct JointCommandLimits {
  double max_abs_torque_nm = 2000.0;
  double max_abs_position = 100.0;
  double max_abs_velocity = 100.0;
  double max_gain = 1e5;
};

/// Content checks (finite first, then bounds); nullopt when the sample's numbers are acceptable.
std::optional<RejectReason> checkContent(const tether_TeleopTarget& m, const TargetLimits& limits);
std::optional<RejectReason> checkContent(const tether_WrenchFeedback& m,
                                         const WrenchLimits& limits);
std::optional<RejectReason> checkContent(const tether_RobotStatus& m, const StatusLimits& limits);
std::optional<RejectReason> checkContent(const tether_RobotState& m,
                                         const RobotStateLimits& limits);
std::optional<RejectReason> checkContent(const tether_JointCommand& m,
                                         const JointCommandLimits& limits);

/// The checks common to every stream, in order: content verdict, freshness, sequence.
/// Restart policy: a sequence number more than SequenceTracker::kWindow below the newest accepted
/// one, or more than SequenceTracker::kMaxJump above it, is a sender restart only when its stamp is
/// fresh (freshness is judged first) and no restart was accepted within the hold-off (1 s). Then
/// it is accepted, counted in restarts(), and the peer clock's estimate is reset (a restarted peer
/// may be another computer). Otherwise it is rejected (reordered when below, out_of_bounds when
/// above) and counted in restartsRefused(), except that a number continuing the numbering from
/// before the restart within the hold-off goes back to it: the old sender is alive, so the
/// "restart" was another sender's (counted in restartsRevoked()). The numbering established
/// first thus keeps being accepted, and an intruder alternating 2^64-1 with normal numbers gets at
/// most one sample per hold-off through.
class SampleGate {
 public:
  static constexpr TimeNs kRestartHoldOff = kNsPerSecond;

  SampleGate(std::string stream, FreshnessLimits freshness, TimeNs log_interval = kNsPerSecond);

  /// Judge freshness through the peer's clock (nullptr: the stamps are in the receiver's clock).
  /// The clock outlives the gate; it may be shared by the gates of one peer's streams.
  void judgeFreshnessWith(PeerClock* clock) { peer_clock_ = clock; }

  /// Returns the reason when the sample must be dropped; counts and (rate-limited) logs it.
  std::optional<RejectReason> check(std::uint64_t seq, TimeNs stamp, TimeNs now,
                                    std::optional<RejectReason> content);
  /// The same with a codec's verdict, whose field the log names.
  std::optional<RejectReason> checkDecoded(std::uint64_t seq, TimeNs stamp, TimeNs now,
                                           const std::optional<ContentError>& content);
  /// The last checked sample's stamp in the receiver's clock, for the one-way latency; nullopt
  /// when it was judged by arrival (no clock estimate: its latency is unknown).
  std::optional<TimeNs> localStamp() const {
    return by_arrival_ ? std::nullopt : std::optional<TimeNs>(local_stamp_);
  }

  /// Forgets the sequence numbers seen so far: the next sample is judged as a stream's first
  /// (a new sender, e.g. another operator taking control, numbers its own samples).
  void restartSequence() { sequence_.reset(); }

  const RejectCounts& rejects() const { return rejects_; }
  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t restarts() const { return restarts_; }
  /// Restarts rejected by the hold-off (also counted as reordered or out_of_bounds).
  std::uint64_t restartsRefused() const { return restarts_refused_; }
  /// Accepted restarts undone because the numbering before them continued.
  std::uint64_t restartsRevoked() const { return restarts_revoked_; }
  const std::string& stream() const { return stream_; }

 private:
  std::optional<RejectReason> sequence(std::uint64_t seq, TimeNs stamp, TimeNs now);
  std::optional<RejectReason> freshness(TimeNs stamp, TimeNs now);
  std::optional<RejectReason> reject(RejectReason reason, std::uint64_t seq, TimeNs stamp,
                                     TimeNs now);

  std::string stream_;
  FreshnessLimits freshness_;
  PeerClock* peer_clock_ = nullptr;
  TimeNs local_stamp_ = 0;
  TimeNs judged_age_ = 0;        // of the last sample judged for freshness
  bool by_arrival_ = false;      // that judgement had no clock estimate
  const char* field_ = nullptr;  // the field the content verdict being judged names
  LogThrottle throttle_;
  LogThrottle restart_throttle_;
  SequenceTracker sequence_;
  RejectCounts rejects_;
  std::uint64_t accepted_ = 0;
  std::uint64_t restarts_ = 0;
  std::uint64_t restarts_refused_ = 0;
  std::uint64_t restarts_revoked_ = 0;
  bool restarted_ = false;  // a restart was accepted, at last_restart_
  TimeNs last_restart_ = 0;
};

/// A gate plus the content limits of one IDL type.
template <typename T, typename Limits>
class Validator {
 public:
  Validator(std::string stream, Limits limits = {}, FreshnessLimits freshness = {},
            TimeNs log_interval = kNsPerSecond)
      : limits_(limits), gate_(std::move(stream), freshness, log_interval) {}

  /// True when the sample may be acted on.
  bool accept(const T& m, TimeNs now) {
    return !gate_.check(m.seq, m.stamp_ns, now, checkContent(m, limits_));
  }
  std::optional<RejectReason> check(const T& m, TimeNs now) {
    return gate_.check(m.seq, m.stamp_ns, now, checkContent(m, limits_));
  }
  /// The content checks alone (e.g. before the sample's echo feeds the peer clock).
  std::optional<RejectReason> checkContentOnly(const T& m) const {
    return checkContent(m, limits_);
  }
  /// The freshness and sequence checks of a sample whose content was judged already (by its
  /// codec's decode, or on arrival), with that verdict.
  std::optional<RejectReason> checkJudged(std::uint64_t seq, TimeNs stamp, TimeNs now,
                                          const std::optional<ContentError>& content) {
    return gate_.checkDecoded(seq, stamp, now, content);
  }
  void judgeFreshnessWith(PeerClock* clock) { gate_.judgeFreshnessWith(clock); }
  /// See SampleGate::restartSequence().
  void restartSequence() { gate_.restartSequence(); }
  std::optional<TimeNs> localStamp() const { return gate_.localStamp(); }
  const std::string& stream() const { return gate_.stream(); }

  const RejectCounts& rejects() const { return gate_.rejects(); }
  std::uint64_t accepted() const { return gate_.accepted(); }
  std::uint64_t restarts() const { return gate_.restarts(); }
  std::uint64_t restartsRefused() const { return gate_.restartsRefused(); }
  std::uint64_t restartsRevoked() const { return gate_.restartsRevoked(); }
  const Limits& limits() const { return limits_; }

 private:
  Limits limits_;
  SampleGate gate_;
};

using TargetValidator = Validator<tether_TeleopTarget, TargetLimits>;
using WrenchValidator = Validator<tether_WrenchFeedback, WrenchLimits>;
using StatusValidator = Validator<tether_RobotStatus, StatusLimits>;
using RobotStateValidator = Validator<tether_RobotState, RobotStateLimits>;
using JointCommandValidator = Validator<tether_JointCommand, JointCommandLimits>;

}  // namespace tether
