#include "robot_server/server/server_status.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <Eigen/Geometry>

#include "common/rotations.hpp"

namespace tether {

ServerCounters AtomicServerCounters::load(std::uint64_t injected_faults) const {
  auto get = [](const std::atomic<std::uint64_t>& c) {
    return c.load(std::memory_order_relaxed);
  };
  ServerCounters out;
  out.ticks = get(ticks);
  out.commands = get(commands);
  out.targets_accepted = get(targets_accepted);
  out.targets_clamped = get(targets_clamped);
  out.passivity_limited = get(passivity_limited);
  out.holds = get(holds);
  out.posture_holds = get(posture_holds);
  out.dampings = get(dampings);
  out.safe_stops = get(safe_stops);
  out.state_losses = get(state_losses);
  out.non_finite = get(non_finite);
  out.qp_failures = get(qp_failures);
  out.stale_states = get(stale_states);
  out.injected_faults = injected_faults;
  return out;
}

namespace {

void copyMessage(char* out, std::size_t capacity, const std::string& text) {
  const std::size_t n = std::min(capacity - 1, text.size());
  std::memcpy(out, text.data(), n);
  out[n] = '\0';
}

tether_ControllerMode wireMode(ControllerMode mode) {
  switch (mode) {
    case ControllerMode::kBaseline:
      return tether_CONTROLLER_BASELINE;
    case ControllerMode::kFeedforward:
      return tether_CONTROLLER_FEEDFORWARD;
    case ControllerMode::kAugmented:
      return tether_CONTROLLER_AUGMENTED;
    case ControllerMode::kFullFeedback:
      return tether_CONTROLLER_FULL_FEEDBACK;
    case ControllerMode::kOracle:
      return tether_CONTROLLER_ORACLE;
  }
  return tether_CONTROLLER_AUGMENTED;
}

tether_RobotMode wireMode(ServerMode mode) {
  switch (mode) {
    case ServerMode::kRunning:
      return tether_ROBOT_MODE_RUNNING;
    case ServerMode::kHold:
    case ServerMode::kPostureHold:
    case ServerMode::kSafeStop:  // controlled, holding: the message says it is the e-stop's
      return tether_ROBOT_MODE_HOLD;
    case ServerMode::kDamping:
    case ServerMode::kNoState:  // not controlled by the server
      return tether_ROBOT_MODE_FAULT;
  }
  return tether_ROBOT_MODE_FAULT;
}

tether_ServerMode observedMode(ServerMode mode) {
  switch (mode) {
    case ServerMode::kRunning:
      return tether_SERVER_MODE_RUNNING;
    case ServerMode::kHold:
      return tether_SERVER_MODE_HOLD;
    case ServerMode::kPostureHold:
      return tether_SERVER_MODE_POSTURE_HOLD;
    case ServerMode::kDamping:
      return tether_SERVER_MODE_DAMPING;
    case ServerMode::kSafeStop:
      return tether_SERVER_MODE_SAFE_STOP;
    case ServerMode::kNoState:
      return tether_SERVER_MODE_NO_STATE;
  }
  return tether_SERVER_MODE_NO_STATE;
}

void put3(const Eigen::Vector3d& v, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = v(i);
}

void toPose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, tether_Pose& out) {
  for (int i = 0; i < 3; ++i) out.position[i] = p(i);
  out.orientation[0] = q.w();
  out.orientation[1] = q.x();
  out.orientation[2] = q.y();
  out.orientation[3] = q.z();
}

/// Why the robot does not simply follow the operator ("" when it does).
std::string statusMessage(const char* fault, const TickRecord& tick) {
  std::string message = fault;
  if (message.empty() && tick.mode == ServerMode::kPostureHold) message = "no usable MPC policy";
  if (message.empty() && tick.mode == ServerMode::kDamping) message = "e-stop engaged: damping";
  if (message.empty() && tick.mode == ServerMode::kSafeStop) {
    message =
        std::string(tick.stop_phase == StopPhase::kStandingUp ? "e-stop released: " : "e-stop: ") +
        stopPhaseName(tick.stop_phase, tick.legged);
  }
  if (message.empty() && tick.mode == ServerMode::kNoState) {
    message = "the robot state is silent: its driver holds";
  }
  if (message.empty() && !tick.have_state) message = "waiting for the robot state";
  if (message.empty()) message = holdReasonName(tick.hold_reason);
  return message;
}

}  // namespace

void ServerStatus::publish(const TickRecord& tick, const ObservedState& observed,
                           const std::string& fault) {
  Snapshot& s = snapshots_.writeSlot();
  s.tick = tick;
  s.observed = observed;
  copyMessage(s.message, sizeof(s.message), fault);
  snapshots_.publish();
}

void ServerStatus::updateMpcRate(const MpcRunner& mpc, TimeNs now) {
  const std::uint64_t published = mpc.numPublished();
  if (status_window_start_ == 0) {
    status_window_start_ = now;
    status_calls_seen_ = published;
  } else if (now - status_window_start_ >= kNsPerSecond) {
    mpc_rate_hz_ = static_cast<double>(published - status_calls_seen_) /
                   nsToSeconds(now - status_window_start_);
    status_window_start_ = now;
    status_calls_seen_ = published;
  }
}

void ServerStatus::fill(tether_RobotStatus& status, ControllerMode mode, const MpcRunner* mpc,
                        TimeNs now) {
  const Snapshot& s = snapshots_.latest();
  status.seq = ++status_seq_;
  status.stamp_ns = now;
  status.mode = wireMode(s.tick.mode);
  status.controller_mode = wireMode(mode);
  toPose(s.tick.ee_position, Eigen::Quaterniond(s.tick.ee_rotation).normalized(),
         status.ee_pose_world);
  toPose(s.tick.base_position, s.observed.base_orientation, status.base_pose_world);
  if (mpc != nullptr) {
    updateMpcRate(*mpc, now);
    status.mpc_solve_time_s = mpc->lastRecord().solve_time;
  }
  status.mpc_rate_hz = mpc_rate_hz_;
  status.policy_age_s = std::isfinite(s.tick.policy_age) ? s.tick.policy_age : -1.0;
  copyMessage(status.message, sizeof(status.message), statusMessage(s.message, s.tick));
}

void ServerStatus::fillObservation(tether_RobotObservation& out, TimeNs now) {
  const Snapshot& s = snapshots_.latest();
  const ObservedState& o = s.observed;
  out.seq = ++observation_seq_;
  out.stamp_ns = now;
  out.mode = observedMode(s.tick.mode);
  out.have_state = s.tick.have_state;
  const int n = std::min<int>(static_cast<int>(o.q.size()), kMaxJoints);
  out.num_joints = static_cast<std::uint32_t>(n);
  for (int i = 0; i < n; ++i) {
    out.q[i] = o.q(i);
    out.dq[i] = o.dq(i);
  }
  toPose(o.base_position, o.base_orientation, out.base_pose_world);
  put3(o.base_linear_velocity, out.base_twist_world);
  put3(o.base_angular_velocity, out.base_twist_world + 3);
  put3(s.tick.ee_position, out.ee_position_world);
  put3(s.tick.ee_reference, out.ee_reference_world);
  put3(s.tick.x_d, out.x_d);
  put3(s.tick.v_d, out.v_d);
}

}  // namespace tether
