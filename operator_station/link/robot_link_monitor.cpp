#include "operator_station/link/robot_link_monitor.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "common/log.hpp"

namespace tether {
namespace {

constexpr TimeNs kSilence = kNsPerSecond;           // nothing heard for this long: unreachable
constexpr TimeNs kConnectGrace = 2 * kNsPerSecond;  // discovery takes a moment at start
constexpr TimeNs kSyncGrace = 5 * kNsPerSecond;     // an estimate takes well under a second
constexpr TimeNs kControlGrace = 2 * kNsPerSecond;  // acquisition is re-requested each second

bool recent(TimeNs t, TimeNs now, TimeNs within) {
  return t >= 0 && now - t <= within;
}

std::string rejectSummary(const char* stream, const RejectCounts* counts) {
  if (counts == nullptr || counts->total() == 0) return "";
  std::string out = fmt::format("{}:", stream);
  for (std::size_t i = 0; i < kRejectReasonCount; ++i) {
    if (counts->count[i] == 0) continue;
    out += fmt::format(" {} {}", counts->count[i], rejectReasonName(static_cast<RejectReason>(i)));
  }
  return out;
}

}  // namespace

const char* robotLinkStateName(RobotLinkState state) {
  switch (state) {
    case RobotLinkState::kConnecting:
      return "connecting";
    case RobotLinkState::kUnreachable:
      return "unreachable";
    case RobotLinkState::kWireVersionRefused:
      return "wire_version_refused";
    case RobotLinkState::kAllRejected:
      return "all_rejected";
    case RobotLinkState::kClockUnreconciled:
      return "clock_unreconciled";
    case RobotLinkState::kNoControl:
      return "no_control";
    case RobotLinkState::kUp:
      return "up";
  }
  return "unknown";
}

RobotLinkMonitor::RobotLinkMonitor(std::string robot, int domain, TimeNs start)
    : robot_(std::move(robot)), domain_(domain), start_(start) {}

void RobotLinkMonitor::onArrival(TimeNs now, bool accepted) {
  last_arrival_ = now;
  if (!accepted) return;
  last_accepted_ = now;
  if (first_accepted_ < 0) first_accepted_ = now;
}

RobotLinkState RobotLinkMonitor::classify(const RobotLinkObservation& seen) const {
  const TimeNs now = seen.now;
  // Whatever arrives (an old robot's status has the same name and type): no current robot_server.
  if (seen.matched_robots == 0 && seen.refused_robots > 0) {
    return RobotLinkState::kWireVersionRefused;
  }
  if (!recent(last_arrival_, now, kSilence)) {
    return now - start_ < kConnectGrace && last_arrival_ < 0 ? RobotLinkState::kConnecting
                                                             : RobotLinkState::kUnreachable;
  }
  if (!recent(last_accepted_, now, kSilence)) return RobotLinkState::kAllRejected;
  const bool synchronized = seen.robot_clock != nullptr && seen.robot_clock->synchronized();
  if (!synchronized && now - first_accepted_ > kSyncGrace) {
    return RobotLinkState::kClockUnreconciled;
  }
  if (!seen.holding_control && not_holding_since_ >= 0 &&
      now - not_holding_since_ > kControlGrace) {
    return RobotLinkState::kNoControl;
  }
  return RobotLinkState::kUp;
}

std::string RobotLinkMonitor::describe(RobotLinkState state,
                                       const RobotLinkObservation& seen) const {
  const std::string clock =
      seen.robot_clock != nullptr ? seen.robot_clock->describe(seen.now) : "unknown";
  switch (state) {
    case RobotLinkState::kConnecting:
      return fmt::format("looking for robot '{}' on DDS domain {}", robot_, domain_);
    case RobotLinkState::kUnreachable:
      if (seen.matched_robots == 0) {
        return fmt::format(
            "robot '{}' unreachable: no robot_server matched on DDS domain {}{}; forces faded "
            "(is it running? check --peer/--interface and the firewall, README \"Two computers\")",
            robot_, domain_,
            last_arrival_ < 0 ? ""
                              : fmt::format(", nothing received for {:.1f} s",
                                            nsToSeconds(seen.now - last_arrival_)));
      }
      return fmt::format(
          "robot '{}' silent: nothing received for {:.1f} s although a robot_server is matched "
          "(network path cut, or the server stalled); forces faded",
          robot_,
          last_arrival_ < 0 ? nsToSeconds(seen.now - start_)
                            : nsToSeconds(seen.now - last_arrival_));
    case RobotLinkState::kWireVersionRefused:
      if (seen.refused_robot == nullptr) {
        return fmt::format(
            "robot '{}' speaks another Tether wire version than {}: refused, nothing read from "
            "it; forces faded",
            robot_, kWireVersion);
      }
      return fmt::format(
          "robot '{}' speaks Tether wire version {}: refused, nothing read from it (participant "
          "{}, {} {}); upgrade {} to wire version {}; forces faded",
          robot_, seen.refused_robot->version, seen.refused_robot->participant.str(),
          seen.refused_robot->writes ? "writes" : "reads", seen.refused_robot->topic,
          seen.refused_robot->version < kWireVersion ? "it" : "this station",
          std::max(seen.refused_robot->version, kWireVersion));
    case RobotLinkState::kAllRejected:
      return fmt::format(
          "every sample from robot '{}' rejected for {:.1f} s ({} {}); clock {}; forces faded",
          robot_,
          last_accepted_ < 0 ? nsToSeconds(seen.now - start_)
                             : nsToSeconds(seen.now - last_accepted_),
          rejectSummary("wrench", seen.wrench_rejects),
          rejectSummary("status", seen.status_rejects), clock);
    case RobotLinkState::kClockUnreconciled:
      return fmt::format(
          "the clocks of this station and robot '{}' cannot be reconciled after {:.1f} s: {}; "
          "stamps are judged by arrival only (round trips too long or echoes that do not match)",
          robot_, nsToSeconds(seen.now - first_accepted_), clock);
    case RobotLinkState::kNoControl:
      return fmt::format(
          "not in control of robot '{}': {}; the robot does not follow this station", robot_,
          seen.control_holder[0] == '\0' ? std::string("control not granted yet")
                                         : fmt::format("held by '{}'", seen.control_holder));
    case RobotLinkState::kUp:
      return fmt::format("link to robot '{}' up: clock {}, wrench loss {:.1f} %", robot_, clock,
                         seen.wrench_loss_fraction * 100.0);
  }
  return "";
}

RobotLinkState RobotLinkMonitor::poll(const RobotLinkObservation& seen) {
  if (seen.holding_control) {
    not_holding_since_ = -1;
  } else if (not_holding_since_ < 0) {
    not_holding_since_ = seen.now;
  }
  const RobotLinkState next = classify(seen);
  const bool changed = next != state_;
  state_ = next;
  if (changed) {
    const std::string line = describe(next, seen);  // allocates: on a change only
    if (next == RobotLinkState::kUp) {
      spdlog::info("operator_station: {}", line);
    } else if (next != RobotLinkState::kConnecting) {
      spdlog::warn("operator_station: {}", line);
    }
  }
  return next;
}

}  // namespace tether
