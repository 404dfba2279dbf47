#pragma once
// The simulator inside the robot server's process, behind the RobotInterface. Lockstep: the caller
// advances its SimClock and calls step(). Real-time: start() runs the physics on its own thread,
// paced to the wall clock; state and command cross through lock-free triple buffers.
//
//   InProcessRobot robot(settings, clock);   // reset to the URDF's nominal pose
//   clock.advance(dt); robot.step();         // lockstep
//   robot.latestState(state); robot.sendCommand(command);

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "common/log.hpp"
#include "common/model/robot_model.hpp"
#include "common/triple_buffer.hpp"
#include "protocol/robot_interface.hpp"
#include "sim_robot/hold_controller.hpp"
#include "sim_robot/sim_config.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether {

/// What the joints get while no command is fresh: what sim_robot does without --hold (zero
/// torque) or with it (the hold controller frozen at the posture measured when the fallback
/// engaged: PD + gravity compensation, as a drive does).
enum class CommandFallback { kZeroTorque, kHold };

struct InProcessRobotOptions {
  /// A command older than this (time since sendCommand, on the robot's Clock) is not applied.
  TimeNs command_timeout = 100'000'000;
  CommandFallback fallback = CommandFallback::kHold;
  /// Real-time: steps run back to back after a late wake-up up to this long behind, then
  /// deadlines are dropped (as sim_robot: 50 ms).
  TimeNs max_catch_up = 50'000'000;
  /// Real time: the physics thread's SCHED_FIFO priority (0: normal scheduling), above the WBC's
  /// (80) like a robot's own drives; without the permission, a nice value instead (one log line).
  int realtime_priority = 85;
};

class InProcessRobot final : public RobotInterface {
 public:
  /// Builds the world and the model from the settings and places the robot at the settings'
  /// start pose (useRobotSetup), else at the URDF's nominal pose. Throws std::invalid_argument
  /// when the simulator's joints are not the model's (names, order, count: the wire's order,
  /// protocol/robot_interface.hpp) or the robot has more than tether_MAX_JOINTS.
  InProcessRobot(const SimSettings& settings, Clock& clock,
                 const InProcessRobotOptions& options = {});
  /// The same with the server's model (e.g. a RobotSetup's), which the hold
  /// controller then uses and whose joints the simulator's must be.
  InProcessRobot(const SimSettings& settings, RobotModel model, Clock& clock,
                 const InProcessRobotOptions& options = {});
  /// The robot of a setup in the scene of settings (useRobotSetup), with the setup's model for the
  /// hold controller.
  InProcessRobot(SimSettings scene, const RobotSetup& robot, Clock& clock,
                 const InProcessRobotOptions& options = {});
  ~InProcessRobot() override;
  InProcessRobot(const InProcessRobot&) = delete;
  InProcessRobot& operator=(const InProcessRobot&) = delete;

  // ---- RobotInterface (one caller thread each; never blocks on the physics) ----
  /// The measurement after the newest physics step, stamped with the Clock at that step.
  bool latestState(RobotStateSample& out) override;
  /// Taken by the next physics step. A command for another joint count or with numbers the
  /// protocol's validation refuses (NaN, out of bounds) is dropped and counted.
  void sendCommand(const JointCommandSample& command) override;
  std::string describe() const override;

  // ---- lockstep ----
  /// One physics step: the newest fresh command's torque (commandTorque at the measured state,
  /// like a drive's PD at the physics rate), else the fallback. Throws std::logic_error while
  /// running in real time.
  void step();
  /// Publishes the world's current measurement as the latest state, after changing world()
  /// directly (reset, setVelocity). Throws std::logic_error while running in real time.
  void publishState();

  // ---- real time ----
  /// Starts the physics thread paced at the physics rate. Throws std::logic_error when already
  /// running or when the Clock is simulated (lockstep uses step()).
  void start();
  /// Stops and joins the physics thread (within one physics period); no-op when not running.
  void stop();
  bool running() const { return running_.load(std::memory_order_acquire); }

  /// The simulated world. Touch it only while not running.
  SimWorld& world() { return world_; }
  const SimWorld& world() const { return world_; }
  const RobotModel& model() const { return model_; }
  const HoldController& holdController() const { return hold_; }
  int numJoints() const { return num_joints_; }
  const InProcessRobotOptions& options() const { return options_; }

  // ---- counters (readable from any thread) ----
  std::uint64_t steps() const { return steps_.load(std::memory_order_relaxed); }
  /// Commands the physics took from the caller (each at most once).
  std::uint64_t commandsTaken() const { return commands_taken_.load(std::memory_order_relaxed); }
  /// Steps that applied the fallback (no command yet, or the newest older than the timeout).
  std::uint64_t fallbackSteps() const { return fallback_steps_.load(std::memory_order_relaxed); }
  std::uint64_t commandsRejected() const {
    return commands_rejected_.load(std::memory_order_relaxed);
  }
  /// Real time: steps started more than one period late, deadlines dropped (RealtimePacer).
  std::uint64_t lateSteps() const { return late_steps_.load(std::memory_order_relaxed); }
  std::uint64_t droppedSteps() const { return dropped_steps_.load(std::memory_order_relaxed); }

 private:
  struct TimedCommand {
    JointCommandSample command;
    TimeNs received = 0;
  };

  void physicsStep();
  void publishMeasurement();
  void runRealtime();

  Clock& clock_;
  InProcessRobotOptions options_;
  SimWorld world_;
  RobotModel model_;
  int num_joints_;
  HoldController hold_;
  Eigen::VectorXd tau_;
  Eigen::VectorXd zero_;

  TripleBuffer<TimedCommand> commands_;    // caller -> physics
  TripleBuffer<RobotStateSample> states_;  // physics -> caller
  bool have_command_ = false;              // physics-owned
  bool in_fallback_ = false;               // physics-owned: frozen at the posture it had then
  std::uint64_t state_seq_ = 0;            // physics-owned
  LogThrottle reject_log_{kNsPerSecond};   // caller-owned

  std::atomic<std::uint64_t> steps_{0};
  std::atomic<std::uint64_t> commands_taken_{0};
  std::atomic<std::uint64_t> fallback_steps_{0};
  std::atomic<std::uint64_t> commands_rejected_{0};
  std::atomic<std::uint64_t> late_steps_{0};
  std::atomic<std::uint64_t> dropped_steps_{0};
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

}  // namespace tether
