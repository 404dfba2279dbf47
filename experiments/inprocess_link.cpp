#include "experiments/inprocess_link.hpp"

#include "operator_station/link/wire_samples.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include <Eigen/Geometry>

namespace tether {
namespace {

/// The three down/up streams draw from independent sequences of the one seed (the same seed in
/// every stage would lose the same packet numbers on every stream).
ImpairmentConfig withStream(ImpairmentConfig config, std::uint64_t stream) {
  config.seed = config.seed * 0x9e3779b97f4a7c15ull + stream;
  return config;
}

}  // namespace

InProcessLink::InProcessLink(const Clock& clock, TeleopServer& server,
                             const LinkImpairment& impairment, double status_rate_hz)
    : clock_(clock),
      server_(server),
      impairment_(impairment),
      status_period_(secondsToNs(1.0 / status_rate_hz)),
      next_status_(clock.now()),
      up_(withStream(impairment.up, 0)),
      wrench_down_(withStream(impairment.down, 1)),
      status_down_(withStream(impairment.down, 2), 1024) {
  if (!(status_rate_hz > 0))
    throw std::invalid_argument("in-process link: status rate must be > 0");
}

std::string InProcessLink::describe() const {
  return fmt::format("in-process lockstep (up {}, down {})", impairment_.up.describe(),
                     impairment_.down.describe());
}

void InProcessLink::publishTarget(const TargetCommand& target) {
  toWire(target, outgoing_);
  if (complete_target_) complete_target_(outgoing_);
  up_.submit(outgoing_, clock_.now());
  ++counters_.targets_sent;
}

void InProcessLink::deliverTargets() {
  up_.release(clock_.now(), [&](const tether_TeleopTarget& m) {
    ++counters_.targets_delivered;
    if (!server_.receiveTarget(m, clock_.now())) ++counters_.targets_rejected;
  });
}

void InProcessLink::afterServerTick() {
  const TimeNs now = clock_.now();
  wrench_down_.submit(server_.wrench(), now);
  ++counters_.wrenches_sent;
  if (now >= next_status_) {
    next_status_ += status_period_;
    if (next_status_ <= now) next_status_ = now + status_period_;
    server_.fillStatus(status_);
    status_down_.submit(status_, now);
    ++counters_.statuses_sent;
  }
}

bool InProcessLink::takeWrench(WrenchSample& out) {
  const TimeNs now = clock_.now();
  bool any = false;
  wrench_down_.release(now, [&](const tether_WrenchFeedback& m) {
    out = wrenchSampleFromWire(m, now);
    ++counters_.wrenches_delivered;
    any = true;
  });
  return any;
}

bool InProcessLink::takeRobotPose(RobotPoseSample& out) {
  const TimeNs now = clock_.now();
  bool any = false;
  status_down_.release(now, [&](const tether_RobotStatus& m) {
    out = robotPoseFromWire(m, now);
    ++counters_.statuses_delivered;
    any = true;
  });
  return any;
}

}  // namespace tether
