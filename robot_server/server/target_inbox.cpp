#include "robot_server/server/target_inbox.hpp"

namespace tether {

TargetInbox::TargetInbox(const std::string& topic, const FreshnessLimits& freshness)
    : validator_(topic, {}, freshness) {}

void TargetInbox::judgeWithOperatorClock() {
  std::lock_guard<std::mutex> lock(mutex_);
  judge_with_operator_clock_ = true;
  validator_.judgeFreshnessWith(&operator_clock_);
}

void TargetInbox::newSender() {
  std::lock_guard<std::mutex> lock(mutex_);
  validator_.restartSequence();
  operator_clock_.reset();
}

bool TargetInbox::receive(const tether_TeleopTarget& target, TimeNs received) {
  std::lock_guard<std::mutex> lock(mutex_);
  ReceivedTarget& slot = targets_.writeSlot();  // stays this thread's until published
  if (const auto error = decode(target, validator_.limits(), slot.sample)) {
    validator_.checkJudged(target.seq, target.stamp_ns, received, error);
    return false;
  }
  const TargetSample& sample = slot.sample;
  if (judge_with_operator_clock_) feedOperatorClock(sample, received);
  if (validator_.checkJudged(sample.seq, sample.stamp_ns, received, std::nullopt)) return false;
  metrics_.onSample(sample.seq, sample.stamp_ns, received, validator_.localStamp());
  slot.received = received;
  targets_.publish();
  return true;
}

void TargetInbox::feedOperatorClock(const TargetSample& target, TimeNs received) {
  const EchoOutcome echo = operator_clock_.onEcho({.seq = target.echo_wrench_seq,
                                                   .stamp = target.echo_wrench_stamp_ns,
                                                   .peer_received = target.echo_wrench_received_ns,
                                                   .peer_sent = target.stamp_ns},
                                                  received, sent_wrenches_);
  if (echo.used) metrics_.onRoundTrip(echo.round_trip);
}

RejectCounts TargetInbox::rejects() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return validator_.rejects();
}

std::uint64_t TargetInbox::forgedEchoes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return operator_clock_.forgedEchoes();
}

void TargetInbox::fillStatus(tether_RobotStatus& status, TimeNs now) {
  std::lock_guard<std::mutex> lock(mutex_);
  metrics_.update(now);
  metrics_.snapshot().toWire(status.target_link);
  validator_.rejects().toWire(status.target_rejects);
  operator_clock_.toWire(status.operator_clock, now);
}

std::string TargetInbox::describeOperatorClock(TimeNs now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return operator_clock_.describe(now);
}

}  // namespace tether
