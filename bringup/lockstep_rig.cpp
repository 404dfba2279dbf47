#include "bringup/lockstep_rig.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/deploy_files.hpp"

namespace tether {

ServerSettings lockstepServerSettings(const std::string& urdf, const std::string& profile,
                                      const std::string& config) {
  ServerSettings s = loadServerSettings(config.empty() ? projectFile("deploy/robot.yaml") : config);
  s.selectRobot(urdf, profile);
  s.teleop.mpc.mode = ControllerMode::kAugmented;
  s.teleop.mpc.threads = 1;  // deterministic and light on a shared machine
  return s;
}

SimSettings lockstepSimSettings(const RobotSetup& robot, const std::string& config) {
  SimSettings s = loadSimSettings(config.empty() ? projectFile("deploy/sim.yaml") : config);
  useRobotSetup(s, robot);
  return s;
}

LockstepRig::LockstepRig(ServerSettings settings)
    : LockstepRig(settings, lockstepSimSettings(*settings.robot)) {}

LockstepRig::LockstepRig(ServerSettings settings, const SimSettings& sim, const Between& between)
    : clock_(kNsPerSecond),
      robot_(sim, clock_),
      between_(between ? between(robot_) : nullptr),
      interface_(between_ ? between_.get() : &robot_),
      ee_link_(settings.robot->profile().end_effector),
      server_(std::move(settings), *interface_, clock_, ClockMode::kLockstep) {
  sim_period_ = static_cast<TimeNs>(std::llround(robot_.world().timeStep() * 1e9));
  next_sim_ = clock_.now() + sim_period_;
  next_tick_ = clock_.now();
  robot_.publishState();
}

void LockstepRig::run(double seconds, const std::function<void(double)>& operator_fn,
                      const std::function<void()>& after_tick) {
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

tether_TeleopTarget LockstepRig::target(const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d,
                                        bool clutch) {
  tether_TeleopTarget t{};
  t.seq = ++target_seq_;
  t.stamp_ns = clock_.now();
  t.frame = tether_FRAME_WORLD;
  t.clutch_engaged = clutch;
  t.walk_enabled = server_.follower() != nullptr;  // a station set up as its robot is
  for (int i = 0; i < 3; ++i) {
    t.x_d[i] = x_d(i);
    t.v_d[i] = v_d(i);
  }
  t.orientation_d[0] = 1.0;
  return t;
}

bool LockstepRig::send(const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d, bool clutch) {
  return server_.receiveTarget(target(x_d, v_d, clutch), clock_.now());
}

Eigen::Vector3d LockstepRig::eePosition() const {
  return robot_.world().linkPose(ee_link_).translation;
}

}  // namespace tether
