#pragma once
// The target inbox: operator samples from the reception thread, decoded and checked once
// (protocol/target_codec.hpp), then judged for freshness and sequence; the newest kept for the
// WBC tick, the link's statistics and the rejects counted, and the operator's
// clock estimated from the wrench echo each target carries (four timestamps with the target's own
// stamp and reception).

#include <mutex>
#include <string>

#include "common/clock.hpp"
#include "common/triple_buffer.hpp"
#include "protocol/idl/tether.h"
#include "protocol/link_metrics.hpp"
#include "protocol/peer_clock.hpp"
#include "protocol/sent_stamps.hpp"
#include "protocol/target_codec.hpp"
#include "protocol/validation.hpp"
#include "robot_server/server/target_governor.hpp"

namespace tether {

class TargetInbox {
 public:
  TargetInbox(const std::string& topic, const FreshnessLimits& freshness = {});

  /// Judge the targets' stamps through the estimate of the operator's clock (DDS: the operator's
  /// computer has its own clock). Without it the stamps are read as the server's clock (one
  /// process, one clock: lockstep). Call before the first receive().
  void judgeWithOperatorClock();

  /// WBC thread: wrench seq went out stamped stamp (what an echo must match).
  void wrenchSent(std::uint64_t seq, TimeNs stamp) { sent_wrenches_.record(seq, stamp); }
  /// Reception thread: the targets come from another sender from now on (another operator took
  /// control): the sequence seen so far and the estimate of the previous sender's clock are
  /// forgotten, so that neither judges the new one.
  void newSender();
  /// Reception thread: decodes the wire sample; false when rejected (counted by kind, logged at a
  /// bounded rate). Allocates nothing.
  bool receive(const tether_TeleopTarget& target, TimeNs received);
  /// WBC thread: the sample received since the last call, nullptr when none.
  const ReceivedTarget* newest() { return targets_.update() ? &targets_.read() : nullptr; }
  /// Any thread.
  RejectCounts rejects() const;
  std::uint64_t forgedEchoes() const;
  /// Status thread: the link statistics, reject counters and clock estimate of the status sample.
  void fillStatus(tether_RobotStatus& status, TimeNs now);
  /// Any thread: "offset ... s +- ... ms, ..." or "not synchronised (...)".
  std::string describeOperatorClock(TimeNs now) const;

 private:
  /// The target's wrench echo as a clock exchange, when it echoes a wrench this server sent.
  void feedOperatorClock(const TargetSample& target, TimeNs received);

  mutable std::mutex mutex_;
  TargetValidator validator_;
  LinkMetrics metrics_;
  PeerClock operator_clock_{"operator"};
  bool judge_with_operator_clock_ = false;
  SentStamps sent_wrenches_;
  TripleBuffer<ReceivedTarget> targets_;
};

}  // namespace tether
