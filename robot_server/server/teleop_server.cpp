#include "robot_server/server/teleop_server.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/deploy_files.hpp"
#include "common/rotations.hpp"
#include "protocol/streams.hpp"
#include "robot_server/wbc/joint_command.hpp"

namespace tether {

namespace {

using WallClock = std::chrono::steady_clock;

double seconds(WallClock::time_point from, WallClock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

const RobotSetup& setupOf(const ServerSettings& s) {
  if (!s.robot) throw std::invalid_argument("robot_server: no robot (ServerSettings::selectRobot)");
  return *s.robot;
}

int jointCount(const RobotSetup& robot) {
  const int nj = robot.numJoints();
  if (nj > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument("robot_server: " + std::to_string(nj) +
                                " joints do not fit the wire's MAX_JOINTS");
  }
  return nj;
}

/// The obstacle (safety.obstacle_*) grown by its margin and the base's footprint (its farthest
/// nominal foot), horizontally: where the base's origin must not go; empty without an obstacle.
Eigen::AlignedBox2d baseKeepOut(const SafetySettings& safety, const WalkModel& walk) {
  if (!safety.obstacle_enabled) return {};
  double footprint = 0.0;
  for (int k = 0; k < walk.num_feet; ++k) {
    footprint = std::max(footprint, walk.foot_offset[k].norm());
  }
  const double grow = safety.obstacle_margin_m + footprint;
  return Eigen::AlignedBox2d(safety.obstacle_min_world.head<2>().array() - grow,
                             safety.obstacle_max_world.head<2>().array() + grow);
}

}  // namespace

TeleopServer::TeleopServer(ServerSettings settings, RobotInterface& robot_interface, Clock& clock,
                           ClockMode mode)
    : settings_(std::move(settings)),
      robot_(robot_interface),
      clock_(clock),
      tick_period_(static_cast<TimeNs>(std::llround(1e9 / settings_.wbc.rate_hz))),
      problem_(setupOf(settings_), settings_.teleop, settings_.walk),
      policy_(ocp(), settings_.teleop.mpc, secondsToNs(settings_.mpc_latency_s), clock_, mode),
      wbc_(robot(), settings_.wbc),
      estimator_(robot(), secondsToNs(settings_.safety.state_timeout_s)),
      reference_(ocp(), problem_.legged(), wbc_.makeReference(model().nominal_configuration),
                 nsToSeconds(tick_period_)),
      safe_stop_(
          model(), robot().footFrames(),
          SafeStopSettings{settings_.safety.lower_after_s, settings_.safety.rest_height_fraction,
                           settings_.safety.rest_speed}),
      governor_(
          settings_.safety, ocp().layout.extensions.any(), ocp().ee_rotation_ref,
          TargetPassivity{settings_.passivity, settings_.two_port, nsToSeconds(tick_period_)}),
      inbox_(topicName(settings_.robot_name, Stream::kTarget),
             FreshnessLimits{.max_age = secondsToNs(settings_.safety.target_max_age_s)}),
      u_(Eigen::VectorXd::Zero(ocp().problem->dynamics().inputDim())) {
  const RobotModel& m = model();
  const int nj = jointCount(robot());
  command_.setJoints(nj);
  last_.legged = robot().floating();
  spdlog::info("robot_server: {} ({} joints), mode {}, WBC {:.0f} Hz, MPC {}, tool load {:.3f} kg",
               m.name, nj, controllerModeName(settings_.teleop.mpc.mode), settings_.wbc.rate_hz,
               mode == ClockMode::kLockstep ? "lockstep" : "real-time", estimator_.tool().mass);
  if (const LeggedOcp* legged = problem_.legged()) {
    for (const std::string& line : legged->adaptations) spdlog::info("robot_server: mpc: {}", line);
    if (legged->walk) {
      follower_ = std::make_unique<BaseFollower>(legged->walk, nsToSeconds(tick_period_));
      base_keep_out_ = baseKeepOut(settings_.safety, legged->walk->model());
      estimator_.compensateToolInertia(settings_.walk.tool_inertia);
      spdlog::info(
          "robot_server: walk: on; the base follows a target beyond {:.2f} m of the arm's reach at "
          "<= {:.2f} m/s, trotting while it moves",
          settings_.walk.reach_radius, settings_.walk.speed);
    }
  }
  if (settings_.safety.stop == StopBehaviour::kDamping) {
    spdlog::info("robot_server: an e-stop damps the joints (safety.stop: damping)");
  } else if (robot().floating()) {
    spdlog::info(
        "robot_server: an e-stop holds the stance; stopped {:.1f} s, the base lowers to {:.0f} % "
        "of its height at <= {:.3f} m/s (safety.stop: safe)",
        settings_.safety.lower_after_s, 100.0 * settings_.safety.rest_height_fraction,
        settings_.safety.rest_speed);
  } else {
    spdlog::info("robot_server: an e-stop holds the posture (safety.stop: safe)");
  }
}

TeleopServer::~TeleopServer() {
  stop();
}

bool TeleopServer::receiveTarget(const tether_TeleopTarget& target, TimeNs received) {
  if (!inbox_.receive(target, received)) return false;
  AtomicServerCounters::add(counters_.targets_accepted);
  return true;
}

void TeleopServer::setEstop(bool engaged) {
  estop_.store(engaged, std::memory_order_release);
}

void TeleopServer::clearFault() {
  clear_fault_.store(true, std::memory_order_release);
}

void TeleopServer::start() {
  policy_.start();
}

void TeleopServer::stop() {
  policy_.stop();
}

void TeleopServer::requestShutdownHold() {
  shutdown_hold_.store(true, std::memory_order_release);
}

// ---- the tick ----

void TeleopServer::tick() {
  const auto start = WallClock::now();
  const TimeNs now = clock_.now();
  const double t = nsToSeconds(now);
  last_.t = t;
  const TimeNs gap = previous_tick_ > 0 ? now - previous_tick_ : 0;
  previous_tick_ = now;
  AtomicServerCounters::add(counters_.ticks);
  const StateStatus state = estimator_.update(robot_, now);
  if (state == StateStatus::kSilent) {
    AtomicServerCounters::add(counters_.stale_states);
    if (estimator_.haveState()) enter(ServerMode::kNoState);
    publishStatus();
    return;
  }
  if (state == StateStatus::kFault) {
    fault_ = true;
    fault_message_ = estimator_.fault();
  }
  recordMeasurement(state == StateStatus::kFresh);
  if (faultOrStop()) {
    fillWrench(governor_.applied());
    publishStatus();
    return;
  }
  const MeasuredState& measured = estimator_.state();
  // An e-stop mid-walk waits for the feet: the swing finishes and the robot stands first.
  const bool walking_out = estopWaitsForFeet(t);
  const bool stopped = !walking_out && safeStopGoverns(t);
  const bool resumed = resumedAfterGap(gap);
  // Stopped, x_d is frozen at the end-effector like any hold, so the MPC's plan stays one for
  // standing still and the operator's target blends back in after.
  HoldReason forced = HoldReason::kNone;
  if (shutdown_hold_.load(std::memory_order_acquire)) {
    forced = HoldReason::kShutdown;
  } else if (stopped || walking_out) {
    forced = HoldReason::kEstop;
  } else if (resumed) {
    forced = HoldReason::kTargetSilent;  // none was read meanwhile
  }
  const AppliedTarget& target =
      governor_.update(inbox_.newest(), forced, now, measured.ee_position, measured.base,
                       measured.contact_force, measured.contact_torque_tool);
  countTarget(target);
  sayWalkMismatch(target);
  if (follower_) followBase(t, target);
  const auto mpc_start = WallClock::now();
  if (policy_.observe(t, measured.x, target.state)) reference_.onNewPolicy();
  last_.mpc_time = seconds(mpc_start, WallClock::now());
  if (stopped) {
    followSafeStop();
  } else if (followPolicy(t)) {
    enter(target.hold_reason == HoldReason::kNone ? ServerMode::kRunning : ServerMode::kHold);
  } else {
    holdPosture();
  }
  // The F/T sensor's contact wrench is a known external force on the robot for the WBC (filtered
  // and clamped there; ignored when wbc.external_wrench is off).
  wbc_.setExternalWrench(measured.contact_force, measured.contact_torque);
  commandTorques(wbc_.compute(measured.q, measured.v, reference_.reference()));
  fillWrench(target);
  last_.x_d = target.state.x_d;
  last_.v_d = target.state.v_d;
  last_.applied_target_seq = target.seq;
  last_.hold_reason = target.hold_reason;
  last_.tick_time = seconds(start, WallClock::now());
  publishStatus();
}

void TeleopServer::followBase(double t, const AppliedTarget& target) {
  const MeasuredState& measured = estimator_.state();
  BaseMeasurement base;
  base.pose << measured.base.origin.head<2>(), measured.base.yaw;
  base.velocity = measured.v.head<2>();
  BaseDrive drive;
  // A target held off the obstacle: the command yields to it, and the base walks no nearer than
  // under the held target.
  if (!target.obstacle_held) drive.command = target.base_command;
  // Any hold but the clutch's stands the robot where it is: the link lost, an e-stop, the
  // shutdown. A released clutch holds x_d at the end effector, and the base settles under it.
  drive.halt =
      target.hold_reason != HoldReason::kNone && target.hold_reason != HoldReason::kClutchReleased;
  drive.keep_out = base_keep_out_;
  follower_->update(t, base, measured.feet, target.state.x_d, target.state.v_d, drive);
}

bool TeleopServer::estopWaitsForFeet(double t) {
  // Braking from walk.speed, a lead time and a trot period are far within it.
  constexpr double kMaxWait = 2.0;  // s
  bool waits = follower_ && follower_->walking() && !stop_engaged_ &&
               estop_.load(std::memory_order_acquire) &&
               settings_.safety.stop == StopBehaviour::kSafe;
  if (waits && !estop_mid_walk_) {
    estop_mid_walk_since_ = t;
    spdlog::warn(
        "robot_server: e-stop while walking at t {:.3f} s: the swing feet land on the next cycle "
        "boundary and the robot stands, then the safe stop",
        t);
  }
  if (waits && t - estop_mid_walk_since_ > kMaxWait) {
    spdlog::error(
        "robot_server: e-stop: the gait has not stopped {:.1f} s after the e-stop: the safe stop "
        "now, walking",
        kMaxWait);
    waits = false;
  }
  estop_mid_walk_ = waits;
  return waits;
}

void TeleopServer::sayWalkMismatch(const AppliedTarget& target) {
  if (target.seq == 0 || said_walk_mismatch_) return;
  const bool robot_walks = follower_ != nullptr;
  if (target.operator_walks == robot_walks) return;
  said_walk_mismatch_ = true;
  if (robot_walks) {
    spdlog::warn(
        "robot_server: walk: this robot walks (walk.enabled) but the operator station does not: "
        "it holds x_d in its box about the base, so the robot does not walk after it");
  } else {
    spdlog::warn(
        "robot_server: walk: the operator station walks (walk.enabled) but this robot does not: "
        "its target beyond safety.workspace_*_robot is clamped to the box, its base command "
        "ignored");
  }
}

bool TeleopServer::resumedAfterGap(TimeNs gap) {
  if (restart_from_robot_) {  // after a loss of the robot's state (ServerMode::kNoState)
    restart_from_robot_ = false;
    return true;
  }
  if (gap <= secondsToNs(settings_.safety.state_timeout_s)) return false;
  // The server itself was stopped or starved: the robot's driver has fallen back to its own hold
  // meanwhile (frozen where it was, no push). Start again from there, not with the old plan's
  // torques at once (a step into a contact overshoots): the posture held, the plan dropped, x_d
  // frozen at the end-effector and the operator's target blended back in.
  spdlog::warn(
      "robot_server: {:.0f} ms since the last WBC tick: holding where the robot is, the "
      "operator's target blends back in",
      nsToSeconds(gap) * 1e3);
  reference_.releasePosture();
  policy_.drop();
  return true;
}

void TeleopServer::recordMeasurement(bool fresh) {
  last_.have_state = estimator_.haveState();
  if (!fresh) return;
  const MeasuredState& measured = estimator_.state();
  last_.ee_position = measured.ee_position;
  last_.ee_rotation = measured.ee_rotation;
  last_.base_position = measured.base.origin;
  last_.base_yaw = measured.base.yaw;
  last_.contact_force = measured.contact_force;
}

bool TeleopServer::faultOrStop() {
  if (clear_fault_.exchange(false, std::memory_order_acq_rel) && fault_) {
    fault_ = false;
    spdlog::info("robot_server: fault cleared ({})", fault_message_);
    fault_message_.clear();
    enter(ServerMode::kPostureHold);
  }
  if (fault_) {
    damp(fault_message_.c_str());
    return true;
  }
  if (settings_.safety.stop == StopBehaviour::kDamping && estop_.load(std::memory_order_acquire)) {
    damp("e-stop engaged (safety.stop: damping)");
    return true;
  }
  return false;
}

bool TeleopServer::safeStopGoverns(double t) {
  const bool estop = estop_.load(std::memory_order_acquire);
  const MeasuredState& measured = estimator_.state();
  if (estop && !stop_engaged_) {
    stop_engaged_ = true;
    const bool resuming = safe_stop_.active();
    safe_stop_.engage(measured.q, t);
    AtomicServerCounters::add(counters_.safe_stops);
    if (robot().floating() && safe_stop_.restDrop() > 0.0) {
      spdlog::warn(
          "robot_server: e-stop: safe stop, {}; lowers the base {:.3f} m to rest after {:.1f} s",
          resuming ? "holding where it stands up" : "holding the stance", safe_stop_.restDrop(),
          settings_.safety.lower_after_s);
    } else {
      spdlog::warn("robot_server: e-stop: safe stop, {}",
                   robot().floating() ? "holding the stance" : "holding the posture");
    }
  } else if (!estop && stop_engaged_) {
    stop_engaged_ = false;
    safe_stop_.release(t);
    spdlog::info("robot_server: e-stop released: {}",
                 safe_stop_.active() ? "standing up before following" : "following again");
  }
  const StopPhase before = last_.stop_phase;
  const StopPhase phase = safe_stop_.update(t);
  last_.stop_phase = phase;
  if (phase != before && (phase == StopPhase::kLowering || phase == StopPhase::kResting)) {
    spdlog::info("robot_server: e-stop: {}", stopPhaseName(phase, robot().floating()));
  }
  if (phase != StopPhase::kOff) return true;
  if (before != StopPhase::kOff) {
    reference_.releasePosture();  // the policy's reference again, or the posture hold
    if (before == StopPhase::kStandingUp) spdlog::info("robot_server: stood up: following again");
  }
  return false;
}

void TeleopServer::followSafeStop() {
  reference_.followPosture(safe_stop_.q(), safe_stop_.v());
  last_.policy_age = std::numeric_limits<double>::quiet_NaN();
  enter(ServerMode::kSafeStop);
}

void TeleopServer::enter(ServerMode next, const char* why) {
  const ServerMode current = mode_.load(std::memory_order_acquire);
  mode_.store(next, std::memory_order_release);
  if (next == current) return;
  switch (next) {
    case ServerMode::kNoState:
      AtomicServerCounters::add(counters_.state_losses);
      spdlog::error(
          "robot_server: the robot state is silent (> {:.0f} ms): no command; the robot's driver "
          "holds it",
          settings_.safety.state_timeout_s * 1e3);
      forgetPlan();
      restart_from_robot_ = true;  // and the operator's target blends back in
      return;
    case ServerMode::kDamping:
      AtomicServerCounters::add(counters_.dampings);
      spdlog::error("robot_server: damping mode: {}", why != nullptr ? why : "");
      forgetPlan();
      return;
    case ServerMode::kRunning:
    case ServerMode::kHold:
    case ServerMode::kPostureHold:
    case ServerMode::kSafeStop:
      return;
  }
}

void TeleopServer::forgetPlan() {
  if (follower_) follower_->reset();  // standing again, from where the robot is
  wbc_.resetExternalWrench();  // when the WBC runs again, its filter starts from a fresh sample
  reference_.releasePosture();
  safe_stop_.reset();  // an e-stop still engaged stops anew from the posture the robot has then
  stop_engaged_ = false;
  last_.stop_phase = StopPhase::kOff;
  policy_.drop();
}

void TeleopServer::countTarget(const AppliedTarget& target) {
  if (target.entered_hold) AtomicServerCounters::add(counters_.holds);
  if (target.clamped) AtomicServerCounters::add(counters_.targets_clamped);
  if (target.passivity_limited) AtomicServerCounters::add(counters_.passivity_limited);
}

bool TeleopServer::followPolicy(double t) {
  const MeasuredState& measured = estimator_.state();
  const auto start = WallClock::now();
  const PolicySource::Input input = policy_.input(t, u_);
  if (input.policy == nullptr) return false;
  const FeedbackPolicy* policy = input.policy;
  last_.policy_time = seconds(start, WallClock::now());
  if (!reference_.fromPolicy(*policy, input.at, t, u_, measured.feet)) {
    AtomicServerCounters::add(counters_.non_finite);
    return false;
  }
  last_.policy_age = t - policy->stamp();
  last_.policy_id = policy->id();
  last_.ee_reference = reference_.reference().ee_position;
  return true;
}

void TeleopServer::holdPosture() {
  if (reference_.holdPosture(estimator_.state().q)) {
    AtomicServerCounters::add(counters_.posture_holds);
  }
  last_.policy_age = std::numeric_limits<double>::quiet_NaN();
  enter(ServerMode::kPostureHold);
}

void TeleopServer::commandTorques(const WbcOutput& out) {
  last_.qp_time = out.qp_time_s;
  if (!out.constrained || out.status != QpStatus::kSolved) {
    AtomicServerCounters::add(counters_.qp_failures);
  }
  if (out.status != QpStatus::kSolved || !out.tau.allFinite()) {
    fault_ = true;
    fault_message_ = out.status != QpStatus::kSolved
                         ? std::string("WBC QP failed: ") + qpStatusName(out.status)
                         : std::string("non-finite torque");
    if (!out.tau.allFinite()) AtomicServerCounters::add(counters_.non_finite);
    damp(fault_message_.c_str());
    return;
  }
  torqueCommand(out, reference_.reference(), wbc_.driveKp(), wbc_.driveKd(), model().num_base_dofs,
                command_);
  robot_.sendCommand(command_);
  AtomicServerCounters::add(counters_.commands);
}

void TeleopServer::damp(const char* why) {
  enter(ServerMode::kDamping, why);
  dampingCommand(estimator_.state().q, estimator_.haveState(), wbc_.dampingKd(),
                 model().num_base_dofs, command_);
  robot_.sendCommand(command_);
  AtomicServerCounters::add(counters_.commands);
}

void TeleopServer::fillWrench(const AppliedTarget& applied) {
  const MeasuredState& measured = estimator_.state();
  for (int i = 0; i < 3; ++i) {
    wrench_.force_world[i] = measured.contact_force(i);
    wrench_.torque_world[i] = measured.contact_torque_tool(i);
  }
  wrench_.seq += 1;
  // Stamped as it leaves the tick, not at the tick's start: the stamp is one of the operator's four
  // clock timestamps, and the tick's computation would otherwise count as network delay.
  wrench_.stamp_ns = clock_.now();
  inbox_.wrenchSent(wrench_.seq, wrench_.stamp_ns);
  wrench_.applied_target_seq = applied.seq;
  wrench_.applied_target_stamp_ns = applied.stamp;
  wrench_.applied_target_received_ns = applied.received;
  const ReceivedTarget& newest = governor_.newestReceived();
  wrench_.echo_target_seq = newest.sample.seq;
  wrench_.echo_target_stamp_ns = newest.sample.stamp_ns;
  wrench_.echo_target_received_ns = newest.received;
  putEnergyPacket(governor_.energyPacket(), wrench_);
  for (int i = 0; i < 3; ++i) wrench_.target_drift[i] = applied.drift(i);
  wrench_.walk_enabled = follower_ != nullptr;
}

void TeleopServer::publishStatus() {
  last_.mode = mode_.load(std::memory_order_acquire);
  // The estimate in wire terms (no allocation: fixed-capacity vectors, 3x3 maps).
  const MeasuredState& measured = estimator_.state();
  const int nb = model().num_base_dofs;
  const int nj = static_cast<int>(model().joint_names.size());
  if (estimator_.haveState() && measured.q.size() == nb + nj && measured.v.size() == nb + nj) {
    observed_.q = measured.q.tail(nj);
    observed_.dq = measured.v.tail(nj);
    if (robot().floating()) {
      const Eigen::Vector3d euler = measured.q.segment<3>(3);
      observed_.base_position = measured.q.head<3>();
      observed_.base_orientation = eulerZyxToQuaternion(euler);
      observed_.base_linear_velocity = measured.v.head<3>();
      observed_.base_angular_velocity =
          eulerZyxRatesToAngularVelocityWorld(euler) * measured.v.segment<3>(3);
    }
  } else if (observed_.q.size() != nj) {
    observed_.q.setZero(nj);
    observed_.dq.setZero(nj);
  }
  static const std::string kNoFault;
  status_.publish(last_, observed_, fault_ ? fault_message_ : kNoFault);
}

// ---- status ----

void TeleopServer::fillObservation(tether_RobotObservation& out) {
  status_.fillObservation(out, clock_.now());
}

void TeleopServer::fillStatus(tether_RobotStatus& status) {
  const TimeNs now = clock_.now();
  status_.fill(status, settings_.teleop.mpc.mode, policy_.mpc(), now);
  inbox_.fillStatus(status, now);
}

}  // namespace tether
