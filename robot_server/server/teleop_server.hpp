#pragma once
// The robot server's core, transport-agnostic: the target slot, the safety state machine, the MPC
// (its own thread in real time, triggered in lockstep), and the whole-body controller tick that
// evaluates the policy with K_aug on the newest target, solves the QP and commands the robot.
//
//   TeleopServer server(settings, robot, clock, MpcMode::kLockstep);
//   server.receiveTarget(target, received_ns);   // reception thread: validated, latest wins
//   server.tick();                               // WBC thread (or the lockstep loop), 400 Hz
//   publish(server.wrench());                    // after each tick, on the same thread
//   server.fillStatus(status);                   // status thread
//
// Modes: running (operator's target applied), hold (target stream silent beyond its deadline, the
// clutch released, or no operator yet: x_d frozen at the end-effector, v_d decaying to zero; the
// MPC keeps running), posture hold (no usable policy: the WBC holds the posture it had), damping
// (e-stop, a non-finite state or torque, a silent robot: no torque, joint damping only).

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "common/clock.hpp"
#include "common/log.hpp"
#include "common/triple_buffer.hpp"
#include "protocol/idl/tether.h"
#include "protocol/link_metrics.hpp"
#include "protocol/robot_interface.hpp"
#include "protocol/validation.hpp"
#include "robot_server/mpc/mpc_runner.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/server/tool_load.hpp"
#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/oracle_controller.hpp"
#include "robot_server/teleop/teleop_policy.hpp"
#include "robot_server/wbc/whole_body_controller.hpp"

namespace tether {

enum class ServerMode : std::uint8_t { kRunning, kHold, kPostureHold, kDamping };
const char* serverModeName(ServerMode mode);

/// Why the robot does not follow the operator right now.
enum class HoldReason : std::uint8_t {
  kNone,
  kNoOperator,      // no valid target yet
  kTargetSilent,    // beyond the deadline
  kClutchReleased,  // the operator let go
  kShutdown,        // the server is stopping
};
const char* holdReasonName(HoldReason reason);

/// Counters since start (read on any thread).
struct ServerCounters {
  std::uint64_t ticks = 0;
  std::uint64_t commands = 0;
  std::uint64_t targets_accepted = 0;
  std::uint64_t targets_clamped = 0;  // outside the workspace or too fast
  std::uint64_t holds = 0;            // entries into hold
  std::uint64_t posture_holds = 0;    // entries into posture hold
  std::uint64_t dampings = 0;         // entries into damping
  std::uint64_t non_finite = 0;       // ticks whose state, input or torque was not finite
  std::uint64_t qp_failures = 0;      // ticks whose QP needed the unconstrained fallback or failed
  std::uint64_t stale_states = 0;     // ticks without a fresh robot state
  std::uint64_t injected_faults = 0;  // MPC observations corrupted on purpose (tests)
};

/// The tick's view, for tests, recording and status.
struct TickRecord {
  double t = 0.0;           // s on the server clock
  bool have_state = false;  // false until the robot's first state: the poses below mean nothing
  ServerMode mode = ServerMode::kHold;
  HoldReason hold_reason = HoldReason::kNoOperator;
  Eigen::Vector3d x_d = Eigen::Vector3d::Zero();  // applied target (F_w)
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();
  Eigen::Vector3d ee_position = Eigen::Vector3d::Zero();   // measured (F_w)
  Eigen::Vector3d ee_reference = Eigen::Vector3d::Zero();  // where the WBC's reference puts it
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

class TeleopServer {
 public:
  TeleopServer(ServerSettings settings, RobotInterface& robot, Clock& clock, MpcMode mode);
  ~TeleopServer();
  TeleopServer(const TeleopServer&) = delete;
  TeleopServer& operator=(const TeleopServer&) = delete;

  const ServerSettings& settings() const { return settings_; }
  const TeleopOcp& ocp() const { return ocp_; }
  const RobotModel& model() const { return ocp_.model->model(); }
  TimeNs tickPeriod() const { return tick_period_; }

  // ---- reception (one thread) ----
  /// Validates (protocol checks, then the workspace at the next tick) and keeps the newest.
  /// Returns false when rejected (counted by kind, logged at a bounded rate).
  bool receiveTarget(const tether_TeleopTarget& target, TimeNs received);
  /// An e-stop source engaged or released; the robot damps while any source is engaged.
  void setEstop(bool engaged);
  /// Leaves damping after a fault (not after an e-stop, which releases by itself).
  void clearFault();

  // ---- real-time mode ----
  void start();  // the MPC thread
  void stop();   // the robot on hold first (one tick with the hold), then the MPC thread stops

  // ---- the WBC tick (one thread) ----
  void tick();
  /// The WrenchFeedback of the last tick (contact wrench at the F/T sensor in F_w plus the echo).
  const tether_WrenchFeedback& wrench() const { return wrench_; }
  const TickRecord& lastTick() const { return last_; }
  /// The extra augmented targets (mpc.augment_*) of the last tick. Lockstep or the tick thread
  /// only.
  const TargetExtras& augmentedExtras() const { return evaluator_.extras(); }
  /// What the last tick asked of the WBC (model coordinates), and the WBC itself. Lockstep or the
  /// tick thread only: the tick changes both (lastTick() is the copy for other threads).
  const WbcReference& wbcReference() const { return reference_; }
  const WholeBodyController& wbc() const { return wbc_; }
  /// Puts the robot on hold (x_d frozen at the end-effector) for every following tick.
  void requestShutdownHold();

  // ---- status (one thread) ----
  void fillStatus(tether_RobotStatus& status);
  /// The newest tick as the status thread sees it (lastTick() is the WBC thread's).
  const TickRecord& statusTick() { return snapshots_.latest().tick; }
  ServerCounters counters() const;
  RejectCounts targetRejects() const;
  ServerMode mode() const { return mode_.load(std::memory_order_acquire); }
  const MpcRunner* mpc() const { return mpc_.get(); }

  // ---- tests ----
  /// The next `calls` MPC observations are corrupted with a NaN: those solves fail for real.
  void injectMpcFaults(int calls) { inject_faults_.store(calls, std::memory_order_release); }

 private:
  struct ReceivedTarget {
    tether_TeleopTarget msg{};
    TimeNs received = 0;
  };
  struct StatusSnapshot {
    TickRecord tick;
    Eigen::Vector4d base_orientation = Eigen::Vector4d(1, 0, 0, 0);  // w, x, y, z
    double tick_rate_hz = 0.0;
    char message[64] = {};  // the fault, if any
  };

  bool readState(TimeNs now);
  void updateTarget(TimeNs now);
  void enterHold(HoldReason reason, TimeNs now);
  void runMpc(double t);
  bool computeReference(double t);
  void postureReference();
  void sendTorques();
  void sendDamping(const char* why);
  void fillWrench(TimeNs now);
  void publishSnapshot(TimeNs now);

  ServerSettings settings_;
  RobotInterface& robot_;
  Clock& clock_;
  MpcMode mpc_mode_;
  TimeNs tick_period_;
  LeggedOcp legged_;  // legged_.ocp is unused for the arm
  TeleopOcp ocp_;
  bool floating_;
  int nj_;
  std::unique_ptr<CentroidalModelCache> centroidal_;
  std::unique_ptr<MpcRunner> mpc_;
  std::unique_ptr<OracleController> oracle_;
  TeleopPolicyEvaluator evaluator_;
  WholeBodyController wbc_;
  ToolLoad tool_;
  int ft_frame_;
  RobotData data_;  // for FK at the reference and the sensor pose

  // Reception side.
  mutable std::mutex rx_mutex_;
  TargetValidator validator_;
  TripleBuffer<ReceivedTarget> targets_;
  std::atomic<bool> estop_{false};
  std::atomic<bool> clear_fault_{false};

  // WBC side.
  tether_RobotState state_msg_{};
  std::uint64_t last_state_seq_ = 0;
  TimeNs last_state_time_ = 0;
  bool have_state_ = false;
  double last_yaw_ = 0.0;
  Eigen::VectorXd q_, v_;      // model coordinates
  Eigen::VectorXd x_, x_aug_;  // MPC state, unaugmented and augmented
  Eigen::VectorXd u_, x_bar_, u_bar_;
  Eigen::VectorXd joint_offset_;  // integral of (v_j - v_bar_j) since the policy arrived
  FeedbackPolicy policy_;
  bool have_policy_ = false;
  std::uint64_t policy_id_ = 0;
  TimeNs next_trigger_ = 0;
  WbcReference reference_;
  Eigen::VectorXd q_posture_;
  bool have_posture_ = false;
  // Gait: measured foot positions (F_w), where each swing foot lifted off, and its foothold (where
  // it first lifted off: every swing of a trot in place touches down there again, so slips and
  // tracking errors do not add up from step to step).
  std::array<Eigen::Vector3d, 4> foot_measured_{};
  std::array<Eigen::Vector3d, 4> liftoff_{};
  std::array<Eigen::Vector3d, 4> foothold_{};
  std::array<bool, 4> have_foothold_{false, false, false, false};
  std::array<bool, 4> was_stance_{true, true, true, true};
  std::atomic<ServerMode> mode_{ServerMode::kHold};
  HoldReason hold_reason_ = HoldReason::kNoOperator;
  bool hold_started_ = false;
  bool fault_ = false;
  std::string fault_message_;
  std::atomic<bool> shutdown_hold_{false};  // set by any thread
  // Target state.
  ReceivedTarget target_;
  bool have_target_ = false;
  Eigen::Vector3d x_d_ = Eigen::Vector3d::Zero(), v_d_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hold_x_ = Eigen::Vector3d::Zero(), hold_v_ = Eigen::Vector3d::Zero();
  TimeNs hold_since_ = 0;
  bool blending_ = false;
  TimeNs blend_since_ = 0;
  Eigen::Vector3d blend_from_ = Eigen::Vector3d::Zero();
  double blend_s_ = 1.0;  // this tick's resume blend (1: the operator's target as it is)
  Eigen::Vector3d theta_blend_from_ = Eigen::Vector3d::Zero();  // mpc.augment_orientation
  std::uint64_t applied_seq_ = 0;
  TimeNs applied_stamp_ = 0, applied_received_ = 0;
  tether_JointCommand command_{};
  tether_WrenchFeedback wrench_{};
  std::uint64_t wrench_seq_ = 0;
  TickRecord last_;
  LogThrottle warn_throttle_;
  std::atomic<int> inject_faults_{0};

  // Counters: written by the WBC and reception threads without a lock, read anywhere.
  struct AtomicCounters {
    std::atomic<std::uint64_t> ticks{0}, commands{0}, targets_accepted{0}, targets_clamped{0},
        holds{0}, posture_holds{0}, dampings{0}, non_finite{0}, qp_failures{0}, stale_states{0},
        injected_faults{0};
  };
  AtomicCounters counters_;
  TripleBuffer<StatusSnapshot> snapshots_;
  TimeNs rate_window_start_ = 0;
  std::uint64_t rate_window_ticks_ = 0;
  double tick_rate_hz_ = 0.0;

  // Status side.
  LinkMetrics target_metrics_;
  std::uint64_t status_seq_ = 0;
  std::uint64_t status_calls_seen_ = 0;
  TimeNs status_window_start_ = 0;
  double mpc_rate_hz_ = 0.0;
};

}  // namespace tether
