#include "robot_server/server/target_inbox.hpp"

namespace tether {

bool TargetInbox::receive(const tether_TeleopTarget& target, TimeNs received) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!validator_.accept(target, received)) return false;
  metrics_.onSample(target.seq, target.stamp_ns, received);
  ReceivedTarget& slot = targets_.writeSlot();
  slot.msg = target;
  slot.received = received;
  targets_.publish();
  return true;
}

RejectCounts TargetInbox::rejects() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return validator_.rejects();
}

void TargetInbox::fillStatus(tether_RobotStatus& status, TimeNs now) {
  std::lock_guard<std::mutex> lock(mutex_);
  metrics_.update(now);
  metrics_.snapshot().toWire(status.target_link);
  validator_.rejects().toWire(status.target_rejects);
}

}  // namespace tether
