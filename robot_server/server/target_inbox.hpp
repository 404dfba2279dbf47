#pragma once
// The target inbox: operator samples from the reception thread, validated (protocol checks), the
// newest kept for the WBC tick, the link's statistics and the rejects counted.

#include <mutex>
#include <string>

#include "common/clock.hpp"
#include "common/triple_buffer.hpp"
#include "protocol/idl/tether.h"
#include "protocol/link_metrics.hpp"
#include "protocol/validation.hpp"
#include "robot_server/server/target_governor.hpp"

namespace tether {

class TargetInbox {
 public:
  explicit TargetInbox(const std::string& topic) : validator_(topic) {}

  /// Reception thread: false when rejected (counted by kind, logged at a bounded rate).
  bool receive(const tether_TeleopTarget& target, TimeNs received);
  /// WBC thread: the sample received since the last call, nullptr when none.
  const ReceivedTarget* newest() { return targets_.update() ? &targets_.read() : nullptr; }
  /// Any thread.
  RejectCounts rejects() const;
  /// Status thread: the link statistics and reject counters of the status sample.
  void fillStatus(tether_RobotStatus& status, TimeNs now);

 private:
  mutable std::mutex mutex_;
  TargetValidator validator_;
  LinkMetrics metrics_;
  TripleBuffer<ReceivedTarget> targets_;
};

}  // namespace tether
