#pragma once
// The robot server's core, transport-agnostic: one WBC tick reads the robot's state, governs the
// operator's target, hands the MPC its observation, evaluates the policy with K_aug on that target,
// solves the QP and commands the robot.
//
//   TeleopServer server(settings, robot, clock, ClockMode::kLockstep);
//   server.receiveTarget(target, received_ns);   // reception thread: validated, latest wins
//   server.tick();                               // WBC thread (or the lockstep loop), 400 Hz
//   publish(server.wrench());                    // after each tick, on the same thread
//   server.fillStatus(status);                   // status thread
//
// Modes (server_mode.hpp lists them with their transitions and entry actions): running (operator's
// target applied), hold (target stream silent beyond its deadline, the clutch released, or no
// operator yet: x_d frozen at the end-effector, v_d decaying to zero; the MPC keeps running),
// posture hold (no usable policy: the WBC holds the posture it had), safe stop (e-stop: the WBC
// holds the stance and posture through its QP; a legged robot stopped beyond
// safety.lower_after_s lowers itself to rest on its feet, and stands up again on release before it
// follows), no robot state (the state is silent: the server cannot control without it and sends
// nothing, so the robot's driver falls back to its own hold), damping (a non-finite state or
// torque, a failed QP, or an e-stop with safety.stop: damping: no torque, joint damping only).

#include <atomic>
#include <cstdint>
#include <string>

#include "common/clock.hpp"
#include "protocol/idl/tether.h"
#include "protocol/robot_interface.hpp"
#include "protocol/validation.hpp"
#include "robot_server/mpc/mpc_runner.hpp"
#include "robot_server/server/policy_source.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/server/server_status.hpp"
#include "robot_server/server/state_estimate.hpp"
#include "robot_server/server/target_governor.hpp"
#include "robot_server/server/target_inbox.hpp"
#include "robot_server/teleop/base_follower.hpp"
#include "robot_server/teleop/teleop_problem.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"
#include "robot_server/wbc/policy_reference.hpp"
#include "robot_server/wbc/safe_stop.hpp"
#include "robot_server/wbc/whole_body_controller.hpp"

namespace tether {

class TeleopServer {
 public:
  TeleopServer(ServerSettings settings, RobotInterface& robot, Clock& clock, ClockMode mode);
  ~TeleopServer();
  TeleopServer(const TeleopServer&) = delete;
  TeleopServer& operator=(const TeleopServer&) = delete;

  const ServerSettings& settings() const { return settings_; }
  const RobotSetup& robot() const { return *settings_.robot; }
  const TeleopOcp& ocp() const { return problem_.ocp(); }
  /// The problem built for this robot (for a legged one, what it adapted to the robot).
  const TeleopProblem& problem() const { return problem_; }
  /// The base follower when walking (walk.enabled), else nullptr.
  const BaseFollower* follower() const { return follower_.get(); }
  const RobotModel& model() const { return robot().model(); }
  TimeNs tickPeriod() const { return tick_period_; }

  // ---- reception (one thread) ----
  /// The wire's target enters here: decoded and checked once (protocol/target_codec.hpp), judged
  /// for freshness and sequence (then the workspace at the next tick), and the newest kept.
  /// Returns false when rejected (counted by kind, logged at a bounded rate).
  bool receiveTarget(const tether_TeleopTarget& target, TimeNs received);
  /// The operators are on another clock (DDS): judge the targets' stamps through the estimate of
  /// the operator's clock. Before the first receiveTarget().
  void judgeTargetsWithOperatorClock() { inbox_.judgeWithOperatorClock(); }
  /// Another operator holds control now (reception thread, before its first receiveTarget()):
  /// its sequence numbers and its clock are its own.
  void newTargetSender() { inbox_.newSender(); }
  /// Any e-stop engaged (EstopBoard::engaged()) or none: the safe stop while one is (damping with
  /// safety.stop: damping).
  void setEstop(bool engaged);
  /// Leaves damping after a fault (not after an e-stop, which releases by itself).
  void clearFault();

  // ---- real-time mode ----
  void start();  // the MPC thread
  void stop();   // the MPC thread stops (put the robot on hold first: requestShutdownHold)

  // ---- the WBC tick (one thread) ----
  void tick();
  /// The WrenchFeedback of the last tick (contact wrench at the F/T sensor in F_w plus the echo).
  const tether_WrenchFeedback& wrench() const { return wrench_; }
  const TickRecord& lastTick() const { return last_; }
  /// The extra augmented targets (mpc.augment_*) of the last tick. Lockstep or the tick thread
  /// only.
  const TargetExtras& augmentedExtras() const { return governor_.applied().state.extras; }
  /// What the last tick asked of the WBC (model coordinates), and the WBC itself. Lockstep or the
  /// tick thread only: the tick changes both (lastTick() is the copy for other threads).
  const WbcReference& wbcReference() const { return reference_.reference(); }
  const WholeBodyController& wbc() const { return wbc_; }
  /// Puts the robot on hold (x_d frozen at the end-effector) for every following tick.
  void requestShutdownHold();

  // ---- status (one thread) ----
  void fillStatus(tether_RobotStatus& status);
  /// The observer stream's sample: what the server estimates and asks of the WBC (newest tick).
  void fillObservation(tether_RobotObservation& out);
  /// The newest tick as the status thread sees it (lastTick() is the WBC thread's).
  const TickRecord& statusTick() { return status_.latest(); }
  ServerCounters counters() const { return counters_.load(policy_.injectedFaults()); }
  RejectCounts targetRejects() const { return inbox_.rejects(); }
  /// Targets whose wrench echo matched no wrench this server sent (not used for the clock).
  std::uint64_t forgedEchoes() const { return inbox_.forgedEchoes(); }
  /// The estimate of the operator's clock, in words.
  std::string describeOperatorClock() const { return inbox_.describeOperatorClock(clock_.now()); }
  ServerMode mode() const { return mode_.load(std::memory_order_acquire); }
  const MpcRunner* mpc() const { return policy_.mpc(); }

  // ---- tests ----
  /// The next `calls` MPC observations are corrupted with a NaN: those solves fail for real.
  void injectMpcFaults(int calls) { policy_.injectFaults(calls); }

 private:
  void recordMeasurement(bool fresh);
  bool faultOrStop();
  /// The safe stop's edges and phase this tick; true while it governs the WBC's reference.
  bool safeStopGoverns(double t);
  void followSafeStop();
  /// Walking: the operator's base command, or the halt on a hold (the link lost, an e-stop).
  void followBase(double t, const AppliedTarget& target);
  /// An e-stop engaged while the robot walks (safety.stop: safe): true until the feet are down
  /// and the gait stopped (at most 2 s); the safe stop engages after.
  bool estopWaitsForFeet(double t);
  /// Once, when the operator's walk_enabled differs from this robot's walk.enabled.
  void sayWalkMismatch(const AppliedTarget& target);
  /// Whether this tick comes long (gap > safety.state_timeout_s) after the previous one, or is the
  /// first with a state after it was lost; if so, starts again from the robot's posture.
  bool resumedAfterGap(TimeNs gap);
  /// The one place the mode changes (server_mode.hpp): runs the entry action of `next` when the
  /// server was in another mode; why: what made it damp.
  void enter(ServerMode next, const char* why = nullptr);
  /// What the server held was for a robot that may have moved since: the plan, the posture, the
  /// safe stop and the contact wrench's filter are forgotten.
  void forgetPlan();
  void countTarget(const AppliedTarget& target);
  /// The policy's reference for this tick (the input from the last observation); false without a
  /// usable policy.
  bool followPolicy(double t);
  void holdPosture();
  void commandTorques(const WbcOutput& out);
  void damp(const char* why);
  /// The contact wrench and the echo of the operator's sample applied last.
  void fillWrench(const AppliedTarget& applied);
  void publishStatus();

  ServerSettings settings_;
  RobotInterface& robot_;
  Clock& clock_;
  TimeNs tick_period_;
  const TeleopProblem problem_;
  PolicySource policy_;
  WholeBodyController wbc_;
  StateEstimator estimator_;
  PolicyReference reference_;
  std::unique_ptr<BaseFollower> follower_;  // walking (walk.enabled); null otherwise
  Eigen::AlignedBox2d base_keep_out_;       // where the base must not walk (the obstacle)
  SafeStop safe_stop_;
  TargetGovernor governor_;
  TargetInbox inbox_;
  ServerStatus status_;
  AtomicServerCounters counters_;

  // Set by other threads.
  std::atomic<bool> estop_{false};
  std::atomic<bool> clear_fault_{false};
  std::atomic<bool> shutdown_hold_{false};
  std::atomic<ServerMode> mode_{ServerMode::kHold};

  // The tick's.
  bool fault_ = false;
  bool stop_engaged_ = false;    // the safe stop saw the e-stop engaged
  bool estop_mid_walk_ = false;  // an e-stop waits for the gait to stop, since:
  double estop_mid_walk_since_ = 0.0;
  bool said_walk_mismatch_ = false;
  TimeNs previous_tick_ = 0;  // clock time of the previous tick
  bool restart_from_robot_ = false;
  std::string fault_message_;
  Eigen::VectorXd u_;           // the WBC input from the policy
  JointCommandSample command_;  // sized to the robot's joints
  tether_WrenchFeedback wrench_{};
  TickRecord last_;
  ObservedState observed_;  // the estimate handed to the status thread, sized to the joints
};

}  // namespace tether
