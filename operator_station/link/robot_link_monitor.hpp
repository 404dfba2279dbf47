#pragma once
// What the operator is told about the link to the robot: one state, and one plain line each time
// it changes (robot unreachable or of another wire version, every sample rejected, clocks that
// cannot be reconciled, control held by another, link up with its offset, round trip and loss).
// The force fade itself is the renderer's (feedback older than its timeout); this says why.

#include <cstdint>
#include <string>

#include "common/clock.hpp"
#include "protocol/peer_clock.hpp"
#include "protocol/validation.hpp"
#include "protocol/wire_version.hpp"

namespace tether {

enum class RobotLinkState : std::uint8_t {
  kConnecting,          // just started: nothing heard yet, not for long
  kUnreachable,         // nothing received from the robot (no robot_server matched, or silent)
  kWireVersionRefused,  // no current robot_server, one of another wire version: refused
  kAllRejected,         // samples arrive, every one rejected
  kClockUnreconciled,   // samples accepted by arrival, but no clock estimate after a while
  kNoControl,           // the link works, another operator (or nobody) holds control
  kUp,
};
const char* robotLinkStateName(RobotLinkState state);

/// What the link saw since the last poll.
struct RobotLinkObservation {
  TimeNs now = 0;
  std::uint32_t matched_robots = 0;  // robot_server readers matched by the target writer
  bool holding_control = false;
  const char* control_holder = "";  // from the newest grant ("" when free or unknown)
  const RejectCounts* wrench_rejects = nullptr;
  const RejectCounts* status_rejects = nullptr;
  const PeerClock* robot_clock = nullptr;
  double wrench_loss_fraction = 0.0;  // over the last second
  /// Endpoints of robot servers of another wire version present now (WireVersionWatch), and the
  /// newest refusal of one, for the words (nullptr: not known).
  std::uint32_t refused_robots = 0;
  const WireVersionRefusal* refused_robot = nullptr;
};

class RobotLinkMonitor {
 public:
  RobotLinkMonitor(std::string robot, int domain, TimeNs start);

  /// Reception: a sample arrived from the robot, and whether it was accepted.
  void onArrival(TimeNs now, bool accepted);
  /// Every so often (the link calls it at 10 Hz): the state now; logs one line when it changed
  /// (allocation-free otherwise).
  RobotLinkState poll(const RobotLinkObservation& seen);

  RobotLinkState state() const { return state_; }
  /// The current state in one line, with the figures of now (allocates: not for the haptic tick).
  std::string line(const RobotLinkObservation& seen) const { return describe(state_, seen); }

 private:
  RobotLinkState classify(const RobotLinkObservation& seen) const;
  std::string describe(RobotLinkState state, const RobotLinkObservation& seen) const;

  std::string robot_;
  int domain_;
  TimeNs start_;
  TimeNs last_arrival_ = -1;
  TimeNs last_accepted_ = -1;
  TimeNs first_accepted_ = -1;
  TimeNs not_holding_since_ = -1;
  RobotLinkState state_ = RobotLinkState::kConnecting;
};

}  // namespace tether
