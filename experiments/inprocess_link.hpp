#pragma once
// An OperatorLink that connects a HapticLoop to a TeleopServer in the same process, in lockstep on
// one SimClock, through seeded impairment stages (the operator's --impair: up for the targets,
// down for the wrench and the status), so that a run is the same for the same seed.
//
//   InProcessLink link(clock, server, impairment);
//   HapticLoop loop(clock, device, link, parameters);
//   // the event loop, in time order:
//   loop.tick();                       // publishTarget -> up stage
//   link.deliverTargets();             // due targets -> server.receiveTarget(msg, due)
//   server.tick(); link.afterServerTick();   // wrench (every tick), status (~20 Hz) -> down
//   link.nextDue();                    // the next target delivery, an event of its own

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "common/clock.hpp"
#include "operator_station/link/operator_link.hpp"
#include "protocol/idl/tether.h"
#include "protocol/impairment.hpp"
#include "protocol/impairment_stage.hpp"
#include "robot_server/server/teleop_server.hpp"

namespace tether {

struct InProcessLinkCounters {
  std::uint64_t targets_sent = 0;
  std::uint64_t targets_delivered = 0;
  std::uint64_t targets_rejected = 0;  // by the server's validation (e.g. stale after a long delay)
  std::uint64_t wrenches_sent = 0;
  std::uint64_t wrenches_delivered = 0;
  std::uint64_t statuses_sent = 0;
  std::uint64_t statuses_delivered = 0;
};

class InProcessLink final : public OperatorLink {
 public:
  /// status_rate_hz: how often the robot's status (the pose for F_r) goes down, as RobotStatus.
  InProcessLink(const Clock& clock, TeleopServer& server, const LinkImpairment& impairment,
                double status_rate_hz = 20.0);

  // ---- OperatorLink (the haptic loop's side) ----
  void publishTarget(const TargetCommand& target) override;
  bool takeWrench(WrenchSample& out) override;
  bool takeRobotPose(RobotPoseSample& out) override;
  std::string describe() const override;

  // ---- the robot's side (the event loop calls these) ----
  /// Hands every target due by now to the server, stamped received at its due time.
  void deliverTargets();
  /// After each server tick: its wrench, and the status when one is due, into the down stages.
  void afterServerTick();
  /// When the next target arrives at the server, if one is in flight.
  std::optional<TimeNs> nextDue() const { return up_.nextDue(); }

  const InProcessLinkCounters& counters() const { return counters_; }
  /// Completes each target as it leaves (after the station's own fields): the twist experiments'
  /// orientation target. Empty: the targets go as the station made them.
  void setTargetCompletion(std::function<void(tether_TeleopTarget&)> complete) {
    complete_target_ = std::move(complete);
  }
  const ImpairmentModel& upModel() const { return up_.model(); }
  const ImpairmentModel& downModel() const { return wrench_down_.model(); }

 private:
  const Clock& clock_;
  TeleopServer& server_;
  LinkImpairment impairment_;
  TimeNs status_period_;
  TimeNs next_status_;
  ImpairmentStage<tether_TeleopTarget> up_;
  ImpairmentStage<tether_WrenchFeedback> wrench_down_;
  ImpairmentStage<tether_RobotStatus> status_down_;
  tether_TeleopTarget outgoing_{};
  std::function<void(tether_TeleopTarget&)> complete_target_;
  tether_RobotStatus status_{};
  InProcessLinkCounters counters_;
};

}  // namespace tether
