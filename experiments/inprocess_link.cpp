#include "experiments/inprocess_link.hpp"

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
  tether_TeleopTarget& m = outgoing_;
  m = tether_TeleopTarget{};
  m.seq = target.seq;
  m.stamp_ns = target.stamp_ns;
  m.frame = tether_FRAME_WORLD;
  m.clutch_engaged = target.clutch_engaged;
  for (int i = 0; i < 3; ++i) {
    m.x_d[i] = target.x_d_world(i);
    m.v_d[i] = target.v_d_world(i);
  }
  m.orientation_d[0] = 1.0;
  up_.submit(m, clock_.now());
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
    out.seq = m.seq;
    out.stamp_ns = m.stamp_ns;
    out.received_ns = now;
    out.force_world = Eigen::Vector3d(m.force_world[0], m.force_world[1], m.force_world[2]);
    out.torque_world = Eigen::Vector3d(m.torque_world[0], m.torque_world[1], m.torque_world[2]);
    out.applied_target_seq = m.applied_target_seq;
    out.applied_target_stamp_ns = m.applied_target_stamp_ns;
    ++counters_.wrenches_delivered;
    any = true;
  });
  return any;
}

bool InProcessLink::takeRobotPose(RobotPoseSample& out) {
  const TimeNs now = clock_.now();
  bool any = false;
  status_down_.release(now, [&](const tether_RobotStatus& m) {
    const auto& base = m.base_pose_world;
    const Eigen::Quaterniond q(base.orientation[0], base.orientation[1], base.orientation[2],
                               base.orientation[3]);
    out.seq = m.seq;
    out.received_ns = now;
    out.base_world.rotation = q.normalized().toRotationMatrix();
    out.base_world.translation =
        Eigen::Vector3d(base.position[0], base.position[1], base.position[2]);
    out.ee_world = Eigen::Vector3d(m.ee_pose_world.position[0], m.ee_pose_world.position[1],
                                   m.ee_pose_world.position[2]);
    out.running = m.mode == tether_ROBOT_MODE_RUNNING;
    ++counters_.statuses_delivered;
    any = true;
  });
  return any;
}

}  // namespace tether
