#pragma once
// A lockstep rig for the robot server: one SimClock drives the in-process simulator (every physics
// step), the server's WBC ticks and the test's operator; the MPC's policies become visible after
// the emulated latency. Same inputs, same numbers.

#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "common/clock.hpp"
#include "common/deploy_files.hpp"
#include "robot_server/server/teleop_server.hpp"
#include "robot_server/teleop/teleop_ocp.hpp"
#include "sim_robot/inprocess_robot.hpp"
#include "sim_robot/sim_config.hpp"

namespace tether::test {

// The shipped robots (deploy/robots, each with its profile).
inline const std::string kQuadrupedUrdf = "deploy/robots/quadruped_manipulator.urdf";
inline const std::string kArmUrdf = "deploy/robots/arm_fixed_base.urdf";

/// deploy/sim.yaml's scene with the robot of the server's settings in it.
inline SimSettings simSettingsFor(const RobotSetup& robot) {
  SimSettings s = loadSimSettings(projectFile("deploy/sim.yaml"));
  useRobotSetup(s, robot);
  return s;
}
inline SimSettings simSettingsFor(const std::string& urdf, const std::string& profile = "") {
  return simSettingsFor(loadRobotSetup(urdf, profile));
}

inline ServerSettings serverSettingsFor(const std::string& urdf,
                                        ControllerMode mode = ControllerMode::kAugmented,
                                        const std::string& profile = "") {
  ServerSettings s = loadServerSettings(projectFile("deploy/robot.yaml"));
  s.selectRobot(urdf, profile);
  s.teleop.mpc.mode = mode;
  s.teleop.mpc.threads = 1;  // deterministic and light on a shared machine
  return s;
}

/// Passes the robot through, or corrupts the states it reports (a broken driver or sensor).
class CorruptibleRobot final : public RobotInterface {
 public:
  explicit CorruptibleRobot(RobotInterface& robot) : robot_(robot) {}
  bool latestState(RobotStateSample& out) override {
    if (!robot_.latestState(out)) return false;
    if (corrupt_) out.dq(0) = std::nan("");
    return true;
  }
  void sendCommand(const JointCommandSample& command) override {
    last_command_ = command;
    ++commands_;
    robot_.sendCommand(command);
  }
  std::string describe() const override { return robot_.describe(); }
  void setCorrupt(bool corrupt) { corrupt_ = corrupt; }
  const JointCommandSample& lastCommand() const { return last_command_; }
  std::uint64_t commands() const { return commands_; }

 private:
  RobotInterface& robot_;
  bool corrupt_ = false;
  JointCommandSample last_command_;
  std::uint64_t commands_ = 0;
};

class LockstepRig {
 public:
  explicit LockstepRig(ServerSettings settings, SimSettings sim = {}, bool custom_sim = false)
      : clock_(kNsPerSecond),
        robot_(custom_sim ? sim : simSettingsFor(*settings.robot), clock_),
        interface_(robot_),
        ee_link_(settings.robot->profile().end_effector),
        server_(std::move(settings), interface_, clock_, ClockMode::kLockstep) {
    sim_period_ = static_cast<TimeNs>(std::llround(robot_.world().timeStep() * 1e9));
    next_sim_ = clock_.now() + sim_period_;
    next_tick_ = clock_.now();
    robot_.publishState();
  }

  SimClock& clock() { return clock_; }
  InProcessRobot& robot() { return robot_; }
  CorruptibleRobot& interface() { return interface_; }
  SimWorld& world() { return robot_.world(); }
  TeleopServer& server() { return server_; }
  double now() const { return nsToSeconds(clock_.now()); }

  /// Advances time by `seconds`: physics steps and WBC ticks in time order; before each tick,
  /// operator(t) may hand the server targets.
  void run(double seconds, const std::function<void(double)>& operator_fn = {},
           const std::function<void()>& after_tick = {}) {
    const TimeNs end = clock_.now() + static_cast<TimeNs>(std::llround(seconds * 1e9));
    while (true) {
      const TimeNs next = std::min(next_sim_, next_tick_);
      if (next > end) break;
      clock_.set(next);
      if (next == next_tick_) {
        if (operator_fn) operator_fn(now());
        server_.tick();
        if (after_tick) after_tick();
        next_tick_ += server_.tickPeriod();
      }
      if (next == next_sim_) {
        robot_.step();
        next_sim_ += sim_period_;
      }
    }
    clock_.set(end);
  }

  /// A target as an operator station would send it (F_w), stamped now.
  tether_TeleopTarget target(const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d,
                             bool clutch = true) {
    tether_TeleopTarget t{};
    t.seq = ++target_seq_;
    t.stamp_ns = clock_.now();
    t.frame = tether_FRAME_WORLD;
    t.clutch_engaged = clutch;
    for (int i = 0; i < 3; ++i) {
      t.x_d[i] = x_d(i);
      t.v_d[i] = v_d(i);
    }
    t.orientation_d[0] = 1.0;
    return t;
  }
  bool send(const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d, bool clutch = true) {
    return server_.receiveTarget(target(x_d, v_d, clutch), clock_.now());
  }

  /// The end-effector's true position (the simulator's ground truth).
  Eigen::Vector3d eePosition() const { return robot_.world().linkPose(ee_link_).translation; }

 private:
  SimClock clock_;
  InProcessRobot robot_;
  CorruptibleRobot interface_;
  std::string ee_link_;  // the profile's end effector
  TeleopServer server_;
  TimeNs sim_period_ = 0;
  TimeNs next_sim_ = 0;
  TimeNs next_tick_ = 0;
  std::uint64_t target_seq_ = 0;
};

}  // namespace tether::test
