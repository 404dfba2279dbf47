#pragma once
// The server's status: its mode, counters, the tick's record, rates, and the RobotStatus sample
// built from them for the status thread.

#include <atomic>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "common/triple_buffer.hpp"
#include "protocol/idl/tether.h"
#include "protocol/robot_samples.hpp"
#include "robot_server/mpc/mpc_runner.hpp"
#include "robot_server/server/server_mode.hpp"
#include "robot_server/server/target_governor.hpp"
#include "robot_server/teleop/controller_mode.hpp"
#include "robot_server/wbc/safe_stop.hpp"

namespace tether {

/// Counters since start (read on any thread).
struct ServerCounters {
  std::uint64_t ticks = 0;
  std::uint64_t commands = 0;
  std::uint64_t targets_accepted = 0;
  std::uint64_t targets_clamped = 0;    // outside the workspace or too fast
  std::uint64_t passivity_limited = 0;  // ticks the two-port layer slowed the operator's target
  std::uint64_t holds = 0;              // entries into hold
  std::uint64_t posture_holds = 0;      // entries into posture hold
  std::uint64_t dampings = 0;           // entries into damping
  std::uint64_t safe_stops = 0;         // entries into the safe stop
  std::uint64_t state_losses = 0;       // entries into kNoState (the robot's state silent)
  std::uint64_t non_finite = 0;         // ticks whose state, input or torque was not finite
  std::uint64_t qp_failures = 0;      // ticks whose QP needed the unconstrained fallback or failed
  std::uint64_t stale_states = 0;     // ticks without a fresh robot state
  std::uint64_t injected_faults = 0;  // MPC observations corrupted on purpose (tests)
};

/// The same, written by the WBC and reception threads without a lock.
struct AtomicServerCounters {
  std::atomic<std::uint64_t> ticks{0}, commands{0}, targets_accepted{0}, targets_clamped{0},
      passivity_limited{0}, holds{0}, posture_holds{0}, dampings{0}, safe_stops{0}, state_losses{0},
      non_finite{0}, qp_failures{0}, stale_states{0};
  static void add(std::atomic<std::uint64_t>& counter) {
    counter.fetch_add(1, std::memory_order_relaxed);
  }
  /// A copy; injected_faults is the policy source's.
  ServerCounters load(std::uint64_t injected_faults) const;
};

/// The tick's view, for tests, recording and status.
struct TickRecord {
  double t = 0.0;           // s on the server clock
  bool have_state = false;  // false until the robot's first state: the poses below mean nothing
  ServerMode mode = ServerMode::kHold;
  StopPhase stop_phase = StopPhase::kOff;  // the safe stop's (kOff outside it)
  bool legged = false;                     // a floating base on feet (for the stop's words)
  HoldReason hold_reason = HoldReason::kNoOperator;
  Eigen::Vector3d x_d = Eigen::Vector3d::Zero();  // applied target (F_w)
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();
  Eigen::Vector3d ee_position = Eigen::Vector3d::Zero();      // measured (F_w)
  Eigen::Matrix3d ee_rotation = Eigen::Matrix3d::Identity();  // measured (F_w)
  Eigen::Vector3d ee_reference = Eigen::Vector3d::Zero();     // where the WBC's reference puts it
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  double base_yaw = 0.0;                                    // rad
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();  // F/T, tool weight removed (F_w)
  double policy_age = 0.0;  // s since the policy's observation (NaN: none)
  std::uint64_t policy_id = 0;
  std::uint64_t applied_target_seq = 0;
  double tick_time = 0.0;    // s of wall clock for the whole tick
  double policy_time = 0.0;  // s for evaluating the policy (u = u_bar + K_aug ...)
  double qp_time = 0.0;
  double mpc_time = 0.0;  // s spent in the MPC this tick (lockstep: a triggered solve runs here)
};

/// What the server estimates of the robot, for the observer stream: the joints in the model's
/// order, the base pose and twist in F_w (identity and zero for a fixed base). Fixed capacity:
/// copying it allocates nothing.
struct ObservedState {
  JointVector q, dq;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();
};

/// The tick's record handed to the status thread, and what that thread publishes from it.
class ServerStatus {
 public:
  /// After each tick (WBC thread): the record, the estimated state and the fault message ("" when
  /// none).
  void publish(const TickRecord& tick, const ObservedState& observed, const std::string& fault);
  /// The newest tick as the status thread sees it.
  const TickRecord& latest() { return snapshots_.latest().tick; }
  /// Fills the status sample's mode, poses, MPC figures and message (status thread); the target
  /// link and reject counters are the caller's.
  void fill(tether_RobotStatus& status, ControllerMode mode, const MpcRunner* mpc, TimeNs now);
  /// Fills the observer stream's sample from the newest tick (status thread).
  void fillObservation(tether_RobotObservation& out, TimeNs now);

 private:
  struct Snapshot {
    TickRecord tick;
    ObservedState observed;
    char message[64] = {};  // the fault, if any
  };
  void updateMpcRate(const MpcRunner& mpc, TimeNs now);

  TripleBuffer<Snapshot> snapshots_;
  // Status side.
  std::uint64_t status_seq_ = 0;
  std::uint64_t observation_seq_ = 0;
  std::uint64_t status_calls_seen_ = 0;
  TimeNs status_window_start_ = 0;
  double mpc_rate_hz_ = 0.0;
};

}  // namespace tether
