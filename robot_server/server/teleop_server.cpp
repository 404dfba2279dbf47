#include "robot_server/server/teleop_server.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <Eigen/Geometry>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/rotations.hpp"
#include "protocol/streams.hpp"
#include "robot_server/ocp/target_augmentation.hpp"

namespace tether {

const char* serverModeName(ServerMode mode) {
  switch (mode) {
    case ServerMode::kRunning:
      return "running";
    case ServerMode::kHold:
      return "hold";
    case ServerMode::kPostureHold:
      return "posture hold";
    case ServerMode::kDamping:
      return "damping";
  }
  return "unknown";
}

const char* holdReasonName(HoldReason reason) {
  switch (reason) {
    case HoldReason::kNone:
      return "";
    case HoldReason::kNoOperator:
      return "no operator target yet";
    case HoldReason::kTargetSilent:
      return "target stream silent";
    case HoldReason::kClutchReleased:
      return "clutch released";
    case HoldReason::kShutdown:
      return "shutting down";
  }
  return "unknown";
}

namespace {

using WallClock = std::chrono::steady_clock;

double seconds(WallClock::time_point from, WallClock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

LeggedOcp maybeLegged(const ServerSettings& s) {
  if (s.robot != RobotKind::kQuadrupedManipulator) return {};
  return buildLeggedOcp(s.teleop.legged, s.teleop.mpc.mode);
}

std::vector<int> feetOf(const LeggedOcp& legged, bool floating) {
  if (!floating) return {};
  return {legged.info.foot_frames.begin(), legged.info.foot_frames.end()};
}

WbcSettings wbcFor(const ServerSettings& s) {
  WbcSettings w = s.wbc;
  w.friction_coefficient = s.teleop.legged.friction_coefficient;
  return w;
}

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

void toPose(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, tether_Pose& out) {
  for (int i = 0; i < 3; ++i) out.position[i] = p(i);
  out.orientation[0] = q.w();
  out.orientation[1] = q.x();
  out.orientation[2] = q.y();
  out.orientation[3] = q.z();
}

}  // namespace

TeleopServer::TeleopServer(ServerSettings settings, RobotInterface& robot, Clock& clock,
                           MpcMode mode)
    : settings_(std::move(settings)),
      robot_(robot),
      clock_(clock),
      mpc_mode_(mode),
      tick_period_(static_cast<TimeNs>(std::llround(1e9 / settings_.wbc.rate_hz))),
      legged_(maybeLegged(settings_)),
      ocp_(settings_.robot == RobotKind::kQuadrupedManipulator
               ? legged_.ocp
               : buildArmOcp(settings_.teleop.arm, settings_.teleop.mpc.mode)),
      floating_(settings_.robot == RobotKind::kQuadrupedManipulator),
      nj_(ocp_.model->model().nv - ocp_.model->model().num_base_dofs),
      evaluator_(settings_.teleop.mpc.mode, ocp_.layout),
      wbc_(ocp_.model->model(), feetOf(legged_, floating_), ocp_.ee_frame, wbcFor(settings_),
           ocp_.model->model().frameIndex(settings_.ft_sensor_link)),
      tool_(toolLoadFromUrdf(resolveProjectPath(settings_.urdf()), settings_.ft_sensor_link)),
      ft_frame_(ocp_.model->model().frameIndex(settings_.ft_sensor_link)),
      data_(ocp_.model->model()),
      validator_(topicName(settings_.robot_name, Stream::kTarget)),
      warn_throttle_(secondsToNs(settings_.safety.log_interval_s)) {
  const RobotModel& m = model();
  if (nj_ > static_cast<int>(tether_MAX_JOINTS)) {
    throw std::invalid_argument("robot_server: " + std::to_string(nj_) +
                                " joints do not fit the wire's MAX_JOINTS");
  }
  const TeleopMpcSettings& mpc = settings_.teleop.mpc;
  const int num_nodes = mpc.numNodes();
  if (mpc.mode == ControllerMode::kOracle) {
    oracle_ =
        std::make_unique<OracleController>(ocp_.problem, mpc, ocp_.coldStartInputs(num_nodes));
  } else {
    MpcSettings ms = mpc.toMpcSettings();
    ms.emulated_latency = secondsToNs(settings_.mpc_latency_s);
    mpc_ = std::make_unique<MpcRunner>(ocp_.problem, ms, ocp_.coldStartInputs(num_nodes), clock_,
                                       mode);
  }
  if (floating_) centroidal_ = std::make_unique<CentroidalModelCache>(legged_.info);
  q_.setZero(m.nq);
  v_.setZero(m.nv);
  x_.setZero(ocp_.layout.base_dim);
  x_aug_.setZero(ocp_.layout.stateDim());
  u_.setZero(ocp_.problem->dynamics().inputDim());
  x_bar_.setZero(ocp_.layout.stateDim());
  u_bar_.setZero(u_.size());
  joint_offset_.setZero(nj_);
  reference_ = wbc_.makeReference(m.nominal_configuration);
  q_posture_ = m.nominal_configuration;
  command_.num_joints = static_cast<std::uint32_t>(nj_);
  spdlog::info("robot_server: {} ({} joints), mode {}, WBC {:.0f} Hz, MPC {}, tool load {:.3f} kg",
               m.name, nj_, controllerModeName(mpc.mode), settings_.wbc.rate_hz,
               mode == MpcMode::kLockstep ? "lockstep" : "real-time", tool_.mass);
}

TeleopServer::~TeleopServer() {
  stop();
}

bool TeleopServer::receiveTarget(const tether_TeleopTarget& target, TimeNs received) {
  std::lock_guard<std::mutex> lock(rx_mutex_);
  if (!validator_.accept(target, received)) return false;
  target_metrics_.onSample(target.seq, target.stamp_ns, received);
  ReceivedTarget& slot = targets_.writeSlot();
  slot.msg = target;
  slot.received = received;
  targets_.publish();
  counters_.targets_accepted.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void TeleopServer::setEstop(bool engaged) {
  estop_.store(engaged, std::memory_order_release);
}

void TeleopServer::clearFault() {
  clear_fault_.store(true, std::memory_order_release);
}

void TeleopServer::start() {
  if (mpc_ && mpc_mode_ == MpcMode::kRealTime) mpc_->start();
}

void TeleopServer::stop() {
  if (mpc_ && mpc_mode_ == MpcMode::kRealTime) mpc_->stop();
}

void TeleopServer::requestShutdownHold() {
  shutdown_hold_.store(true, std::memory_order_release);
}

ServerCounters TeleopServer::counters() const {
  auto load = [](const std::atomic<std::uint64_t>& c) {
    return c.load(std::memory_order_relaxed);
  };
  ServerCounters out;
  out.ticks = load(counters_.ticks);
  out.commands = load(counters_.commands);
  out.targets_accepted = load(counters_.targets_accepted);
  out.targets_clamped = load(counters_.targets_clamped);
  out.holds = load(counters_.holds);
  out.posture_holds = load(counters_.posture_holds);
  out.dampings = load(counters_.dampings);
  out.non_finite = load(counters_.non_finite);
  out.qp_failures = load(counters_.qp_failures);
  out.stale_states = load(counters_.stale_states);
  out.injected_faults = load(counters_.injected_faults);
  return out;
}

RejectCounts TeleopServer::targetRejects() const {
  std::lock_guard<std::mutex> lock(rx_mutex_);
  return validator_.rejects();
}

// ---- the tick ----

bool TeleopServer::readState(TimeNs now) {
  if (!robot_.latestState(state_msg_)) return false;
  if (state_msg_.seq != last_state_seq_ || !have_state_) {
    last_state_seq_ = state_msg_.seq;
    last_state_time_ = now;
  } else if (now - last_state_time_ > secondsToNs(settings_.safety.state_timeout_s)) {
    return false;
  }
  if (static_cast<int>(state_msg_.num_joints) != nj_) {
    fault_ = true;
    fault_message_ = "robot reports " + std::to_string(state_msg_.num_joints) +
                     " joints, the model has " + std::to_string(nj_);
    return true;
  }
  const RobotModel& m = model();
  const int nb = m.num_base_dofs;
  if (floating_) {
    const tether_Pose& pose = state_msg_.base_pose_world;
    const Eigen::Quaterniond orientation(pose.orientation[0], pose.orientation[1],
                                         pose.orientation[2], pose.orientation[3]);
    const Eigen::Matrix3d R = orientation.normalized().toRotationMatrix();
    Eigen::Vector3d euler = rotationToEulerZyx<double>(R);
    euler(0) = have_state_ ? last_yaw_ + wrapAngle(euler(0) - last_yaw_) : euler(0);
    last_yaw_ = euler(0);
    q_.head<3>() = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
    q_.segment<3>(3) = euler;
    v_.head<3>() = Eigen::Map<const Eigen::Vector3d>(state_msg_.base_twist_world);
    v_.segment<3>(3) = angularVelocityWorldToEulerZyxRates<double>(euler) *
                       Eigen::Map<const Eigen::Vector3d>(state_msg_.base_twist_world + 3);
  }
  for (int j = 0; j < nj_; ++j) {
    q_(nb + j) = state_msg_.q[j];
    v_(nb + j) = state_msg_.dq[j];
  }
  have_state_ = true;
  last_.have_state = true;
  if (!q_.allFinite() || !v_.allFinite()) {
    fault_ = true;
    fault_message_ = "non-finite robot state";
    return true;
  }
  if (floating_) {
    ccrba(m, data_, q_, v_);
    x_.head<6>() = data_.centroidal_momentum;
    x_.tail(m.nq) = q_;
  } else {
    forwardKinematics(m, data_, q_);
    x_ = q_;
  }
  updateFramePlacements(m, data_);
  last_.ee_position = data_.frame_placement[ocp_.ee_frame].translation;
  if (floating_) {
    for (int k = 0; k < CentroidalModelInfo::kNumFeet; ++k) {
      foot_measured_[k] = data_.frame_placement[legged_.info.foot_frames[k]].translation;
    }
  }
  last_.base_position = floating_ ? Eigen::Vector3d(q_.head<3>()) : Eigen::Vector3d::Zero();
  last_.base_yaw = floating_ ? q_(3) : 0.0;
  // Contact wrench at the sensor, F_w, without the tool's weight.
  Eigen::Vector3d force = Eigen::Map<const Eigen::Vector3d>(state_msg_.ft_force_world);
  Eigen::Vector3d torque = Eigen::Map<const Eigen::Vector3d>(state_msg_.ft_torque_world);
  tool_.compensate(data_.frame_placement[ft_frame_].rotation, m.gravity_world, force, torque);
  last_.contact_force = force;
  for (int i = 0; i < 3; ++i) {
    wrench_.force_world[i] = force(i);
    wrench_.torque_world[i] = torque(i);
  }
  return true;
}

void TeleopServer::enterHold(HoldReason reason, TimeNs now) {
  hold_x_ = last_.ee_position;
  hold_v_ = v_d_;
  hold_since_ = now;
  blending_ = false;
  counters_.holds.fetch_add(1, std::memory_order_relaxed);
  spdlog::info("robot_server: hold ({}), x_d frozen at [{:.3f}, {:.3f}, {:.3f}]",
               holdReasonName(reason), hold_x_.x(), hold_x_.y(), hold_x_.z());
}

void TeleopServer::updateTarget(TimeNs now) {
  if (targets_.update()) {
    target_ = targets_.read();
    have_target_ = true;
  }
  const SafetySettings& safety = settings_.safety;
  HoldReason reason = HoldReason::kNone;
  if (shutdown_hold_.load(std::memory_order_acquire)) {
    reason = HoldReason::kShutdown;
  } else if (!have_target_) {
    reason = HoldReason::kNoOperator;
  } else if (now - target_.received > secondsToNs(safety.target_deadline_s)) {
    reason = HoldReason::kTargetSilent;
  } else if (!target_.msg.clutch_engaged) {
    reason = HoldReason::kClutchReleased;
  }
  if (reason != HoldReason::kNone) {
    if (hold_reason_ == HoldReason::kNone || !hold_started_) {
      enterHold(reason, now);
      hold_started_ = true;
    }
    hold_reason_ = reason;
    const double tau = safety.hold_decay_s;
    if (tau <= 0.0) {
      v_d_.setZero();
      x_d_ = hold_x_;
    } else {
      const double decay = std::exp(-nsToSeconds(now - hold_since_) / tau);
      v_d_ = hold_v_ * decay;
      x_d_ = hold_x_ + hold_v_ * (tau * (1.0 - decay));
    }
    return;
  }

  // The operator's target, in F_w, inside the workspace and the speed limit.
  Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(target_.msg.x_d);
  Eigen::Vector3d v = Eigen::Map<const Eigen::Vector3d>(target_.msg.v_d);
  const Eigen::Vector3d base = floating_ ? Eigen::Vector3d(q_.head<3>()) : Eigen::Vector3d::Zero();
  const double yaw = floating_ ? q_(3) : 0.0;
  const Eigen::Matrix3d R_yaw = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d x_r, v_r;
  if (target_.msg.frame == tether_FRAME_ROBOT_YAW) {
    x_r = x;
    v_r = v;
  } else {
    x_r = R_yaw.transpose() * (x - base);
    v_r = R_yaw.transpose() * v;
  }
  bool clamped = false;
  for (int i = 0; i < 3; ++i) {
    const double lo = safety.workspace_min_robot(i), hi = safety.workspace_max_robot(i);
    if (x_r(i) < lo || x_r(i) > hi) {
      x_r(i) = std::clamp(x_r(i), lo, hi);
      v_r(i) = 0.0;
      clamped = true;
    }
  }
  if (v_r.norm() > safety.max_target_speed) {
    v_r *= safety.max_target_speed / v_r.norm();
    clamped = true;
  }
  x = base + R_yaw * x_r;
  v = R_yaw * v_r;
  if (clamped) {
    counters_.targets_clamped.fetch_add(1, std::memory_order_relaxed);
    if (warn_throttle_.allow(now)) {
      spdlog::warn("robot_server: target #{} clamped to the workspace / speed limit",
                   target_.msg.seq);
    }
  }
  if (hold_reason_ != HoldReason::kNone) {
    // Resume: blend from the held target to the operator's.
    blending_ = safety.resume_blend_s > 0.0;
    blend_since_ = now;
    blend_from_ = x_d_;
    theta_blend_from_ = evaluator_.extras().theta_d;
    hold_reason_ = HoldReason::kNone;
    spdlog::info("robot_server: following the operator again (target #{})", target_.msg.seq);
  }
  blend_s_ = 1.0;
  if (blending_) {
    const double alpha = nsToSeconds(now - blend_since_) / safety.resume_blend_s;
    if (alpha >= 1.0) {
      blending_ = false;
    } else {
      const double s = alpha * alpha * (3.0 - 2.0 * alpha);
      x = blend_from_ + s * (x - blend_from_);
      v *= s;
      blend_s_ = s;
    }
  }
  x_d_ = x;
  v_d_ = v;
  applied_seq_ = target_.msg.seq;
  applied_stamp_ = target_.msg.stamp_ns;
  applied_received_ = target_.received;
}

void TeleopServer::runMpc(double t) {
  if (ocp_.layout.extensions.any()) {
    // mpc.augment_*: the operator's acceleration and orientation target (F_w) while the server
    // follows the sample as sent; a_d is dropped when the target was clamped or is blending, the
    // orientation blends in on resume as the position does (along the geodesic from the held
    // orientation, omega_d scaled alike), and in a hold the orientation target stays where it
    // was, without angular velocity.
    TargetExtras extras = evaluator_.extras();
    extras.a_d.setZero();
    extras.omega_d.setZero();
    if (hold_reason_ == HoldReason::kNone) {
      const tether_TeleopTarget& msg = target_.msg;
      const bool yaw_frame = msg.frame == tether_FRAME_ROBOT_YAW && floating_;
      const Eigen::Matrix3d R_f =
          yaw_frame ? Eigen::AngleAxisd(q_(3), Eigen::Vector3d::UnitZ()).toRotationMatrix()
                    : Eigen::Matrix3d::Identity();
      const Eigen::Vector3d x_sent =
          (yaw_frame ? Eigen::Vector3d(q_.head<3>()) : Eigen::Vector3d::Zero()) +
          R_f * Eigen::Map<const Eigen::Vector3d>(msg.x_d);
      const Eigen::Vector3d v_sent = R_f * Eigen::Map<const Eigen::Vector3d>(msg.v_d);
      const bool as_sent = (x_d_ - x_sent).norm() < 1e-9 && (v_d_ - v_sent).norm() < 1e-9;
      const Eigen::Quaterniond q_d(msg.orientation_d[0], msg.orientation_d[1], msg.orientation_d[2],
                                   msg.orientation_d[3]);
      extras = targetExtras(ocp_.ee_rotation_ref, msg.has_acceleration && as_sent,
                            R_f * Eigen::Map<const Eigen::Vector3d>(msg.a_d), msg.has_orientation,
                            Eigen::Quaterniond(R_f) * q_d,
                            R_f * Eigen::Map<const Eigen::Vector3d>(msg.omega_d));
      if (blend_s_ < 1.0) {
        const Eigen::Matrix3d R_from = so3Exp(theta_blend_from_);
        const Eigen::Matrix3d R_op = so3Exp(extras.theta_d);
        extras.theta_d = so3Log(so3Exp(blend_s_ * so3Log(R_op * R_from.transpose())) * R_from);
        extras.omega_d *= blend_s_;
      }
    }
    evaluator_.setExtras(extras);
  }
  evaluator_.observation(x_, x_d_, v_d_, x_aug_);
  if (!mpc_) return;  // oracle: solved in computeReference()
  const TimeNs now = clock_.now();
  // An injected fault corrupts this observation only: x_aug_ is restored after handing it over.
  const double first = x_aug_(0);
  auto corrupt = [&] {
    int remaining = inject_faults_.load(std::memory_order_acquire);
    while (remaining > 0 && !inject_faults_.compare_exchange_weak(remaining, remaining - 1)) {
    }
    if (remaining <= 0) return;
    x_aug_(0) = std::numeric_limits<double>::quiet_NaN();
    counters_.injected_faults.fetch_add(1, std::memory_order_relaxed);
  };
  if (mpc_mode_ == MpcMode::kLockstep) {
    mpc_->publishDue();
    if (!mpc_->hasPending() && now >= next_trigger_) {
      corrupt();
      mpc_->trigger(t, x_aug_);
      // A failed solve also took its time: the next one starts after the emulated latency.
      next_trigger_ = now + secondsToNs(settings_.mpc_latency_s);
    }
  } else {
    corrupt();
    mpc_->setObservation(t, x_aug_);
  }
  x_aug_(0) = first;
  if (mpc_->policyBuffer().update()) {
    have_policy_ = true;
    const FeedbackPolicy& policy = mpc_->policyBuffer().read();
    if (policy.id() != policy_id_) {
      policy_id_ = policy.id();
      joint_offset_.setZero();
    }
  }
}

bool TeleopServer::computeReference(double t) {
  const RobotModel& m = model();
  const int nb = m.num_base_dofs;
  const auto start = WallClock::now();
  const FeedbackPolicy* policy = nullptr;
  if (oracle_) {
    // Along its own trajectory (oracle_controller.hpp): the WBC gets a plan to track, not the
    // measured posture back.
    const SolverResult& result = oracle_->input(t, x_aug_, u_, OracleStart::kOwnTrajectory);
    if (!result.policy_valid && oracle_->plan().empty()) return false;
    policy = &oracle_->plan();
  } else {
    if (!have_policy_) return false;
    policy = &mpc_->policyBuffer().read();
    if (policy->empty() || t > policy->times()(policy->numNodes() - 1)) return false;
    evaluator_.evaluate(*policy, t, x_, x_d_, v_d_, u_);
  }
  last_.policy_time = seconds(start, WallClock::now());
  policy->nominalState(t, x_bar_);
  policy->nominalInput(t, u_bar_);
  if (!u_.allFinite() || !x_bar_.allFinite()) {
    counters_.non_finite.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  last_.policy_age = t - policy->stamp();
  last_.policy_id = policy->id();
  const int nu = static_cast<int>(u_.size());
  const auto v_j = u_.tail(nj_);
  const double dt = nsToSeconds(tick_period_);
  joint_offset_ += dt * (v_j - u_bar_.tail(nj_));
  reference_.ee_task = true;
  if (floating_) {
    const int q_offset = ocp_.q_offset;  // 6: after h_com
    reference_.q.head(nb) = x_bar_.segment(q_offset, nb);
    reference_.q.tail(nj_) = x_bar_.segment(q_offset + nb, nj_) + joint_offset_;
    centroidal_->update(x_bar_, u_, false);
    reference_.v.head(nb) = centroidal_->baseVelocity();
    // The gait: stance feet carry the policy's forces; a swing foot steps in place along the
    // schedule's height profile, from where it lifted off back to its foothold.
    const GaitSchedule& gait = legged_.gait();
    for (int k = 0; k < CentroidalModelInfo::kNumFeet; ++k) {
      const bool stance = gait.inContact(k, t);
      if (!stance && was_stance_[k]) {
        liftoff_[k] = foot_measured_[k];
        if (!have_foothold_[k]) foothold_[k] = liftoff_[k];
        have_foothold_[k] = true;
      }
      was_stance_[k] = stance;
      reference_.stance[k] = stance;
      reference_.force.col(k) =
          stance ? Eigen::Vector3d(u_.segment<3>(3 * k)) : Eigen::Vector3d::Zero();
      if (!stance) {
        const SwingFootReference swing = gait.swingFootReference(k, t, liftoff_[k], foothold_[k]);
        reference_.foot_position.col(k) = swing.position;
        reference_.foot_velocity.col(k) = swing.velocity;
        reference_.foot_acceleration.col(k) = swing.acceleration;
      }
    }
  } else {
    reference_.q = x_bar_.head(nj_) + joint_offset_;
  }
  reference_.v.tail(nj_) = v_j;
  (void)nu;
  // The end-effector where the reference posture puts it.
  forwardKinematics(m, data_, reference_.q);
  updateFramePlacements(m, data_);
  reference_.ee_position = data_.frame_placement[ocp_.ee_frame].translation;
  last_.ee_reference = reference_.ee_position;
  reference_.ee_velocity.noalias() =
      frameJacobian(m, data_, ocp_.ee_frame).topRows<3>() * reference_.v;
  if (have_posture_) {
    have_posture_ = false;
    spdlog::info("robot_server: the MPC's policy is back (id {})", policy->id());
  }
  return true;
}

void TeleopServer::postureReference() {
  if (!have_posture_) {
    have_posture_ = true;
    q_posture_ = q_;
    reference_.q = q_posture_;
    reference_.v.setZero();
    reference_.ee_task = false;
    if (floating_) {
      reference_.stance.assign(CentroidalModelInfo::kNumFeet, true);  // every foot down
      was_stance_.fill(true);
      have_foothold_.fill(false);  // the feet may have moved: new footholds when walking resumes
      const Vector forces = gravityCompensatingForces(legged_.info, q_posture_);
      for (int k = 0; k < CentroidalModelInfo::kNumFeet; ++k) {
        reference_.force.col(k) = forces.segment<3>(3 * k);
      }
    }
    counters_.posture_holds.fetch_add(1, std::memory_order_relaxed);
    spdlog::warn("robot_server: no usable MPC policy: holding the posture");
  }
  last_.policy_age = std::numeric_limits<double>::quiet_NaN();
  mode_.store(ServerMode::kPostureHold, std::memory_order_release);
}

void TeleopServer::sendTorques() {
  const WbcOutput& out = wbc_.output();
  const int nb = model().num_base_dofs;
  for (int j = 0; j < nj_; ++j) {
    command_.tau_ff[j] = out.tau(j);
    command_.q_ref[j] = reference_.q(nb + j);
    command_.dq_ref[j] = reference_.v(nb + j);
    command_.kp[j] = wbc_.driveKp()(j);
    command_.kd[j] = wbc_.driveKd()(j);
  }
  command_.seq += 1;
  command_.stamp_ns = clock_.now();
  robot_.sendCommand(command_);
  counters_.commands.fetch_add(1, std::memory_order_relaxed);
}

void TeleopServer::sendDamping(const char* why) {
  if (mode_.load(std::memory_order_acquire) != ServerMode::kDamping) {
    counters_.dampings.fetch_add(1, std::memory_order_relaxed);
    spdlog::error("robot_server: damping mode: {}", why);
  }
  mode_.store(ServerMode::kDamping, std::memory_order_release);
  wbc_.resetExternalWrench();  // when the WBC runs again, its filter starts from a fresh sample
  const int nb = model().num_base_dofs;
  for (int j = 0; j < nj_; ++j) {
    command_.tau_ff[j] = 0.0;
    command_.q_ref[j] = have_state_ && std::isfinite(q_(nb + j)) ? q_(nb + j) : 0.0;
    command_.dq_ref[j] = 0.0;
    command_.kp[j] = 0.0;
    command_.kd[j] = wbc_.dampingKd()(j);
  }
  command_.seq += 1;
  command_.stamp_ns = clock_.now();
  robot_.sendCommand(command_);
  have_posture_ = false;
  have_policy_ = false;  // the plan was made for a robot that has moved since
  counters_.commands.fetch_add(1, std::memory_order_relaxed);
}

void TeleopServer::fillWrench(TimeNs now) {
  wrench_.seq = ++wrench_seq_;
  wrench_.stamp_ns = now;
  wrench_.applied_target_seq = applied_seq_;
  wrench_.applied_target_stamp_ns = applied_stamp_;
  wrench_.applied_target_received_ns = applied_received_;
}

void TeleopServer::tick() {
  const auto start = WallClock::now();
  const TimeNs now = clock_.now();
  const double t = nsToSeconds(now);
  last_.t = t;
  counters_.ticks.fetch_add(1, std::memory_order_relaxed);
  const bool fresh = readState(now);
  if (!fresh) {
    counters_.stale_states.fetch_add(1, std::memory_order_relaxed);
    if (have_state_) sendDamping("the robot state is silent");
    publishSnapshot(now);
    return;
  }
  if (clear_fault_.exchange(false, std::memory_order_acq_rel) && fault_) {
    fault_ = false;
    spdlog::info("robot_server: fault cleared ({})", fault_message_);
    fault_message_.clear();
    mode_.store(ServerMode::kPostureHold, std::memory_order_release);
  }
  if (fault_ || estop_.load(std::memory_order_acquire)) {
    sendDamping(fault_ ? fault_message_.c_str() : "e-stop engaged");
    fillWrench(now);
    publishSnapshot(now);
    return;
  }
  updateTarget(now);
  const auto mpc_start = WallClock::now();
  runMpc(t);
  last_.mpc_time = seconds(mpc_start, WallClock::now());
  const bool policy_ok = computeReference(t);
  if (policy_ok) {
    mode_.store(hold_reason_ == HoldReason::kNone ? ServerMode::kRunning : ServerMode::kHold,
                std::memory_order_release);
  } else {
    postureReference();
  }
  // The F/T sensor's contact wrench (readState) is a known external force on the robot for the
  // WBC (filtered and clamped there; ignored when wbc.external_wrench is off).
  wbc_.setExternalWrench(Eigen::Map<const Eigen::Vector3d>(wrench_.force_world),
                         Eigen::Map<const Eigen::Vector3d>(wrench_.torque_world));
  const WbcOutput& out = wbc_.compute(q_, v_, reference_);
  last_.qp_time = out.qp_time_s;
  if (!out.constrained || out.status != QpStatus::kSolved)
    counters_.qp_failures.fetch_add(1, std::memory_order_relaxed);
  if (out.status != QpStatus::kSolved || !out.tau.allFinite()) {
    fault_ = true;
    fault_message_ = out.status != QpStatus::kSolved
                         ? std::string("WBC QP failed: ") + qpStatusName(out.status)
                         : std::string("non-finite torque");
    if (!out.tau.allFinite()) counters_.non_finite.fetch_add(1, std::memory_order_relaxed);
    sendDamping(fault_message_.c_str());
  } else {
    sendTorques();
  }
  fillWrench(now);
  last_.x_d = x_d_;
  last_.v_d = v_d_;
  last_.applied_target_seq = applied_seq_;
  last_.hold_reason = hold_reason_;
  last_.tick_time = seconds(start, WallClock::now());
  publishSnapshot(now);
}

void TeleopServer::publishSnapshot(TimeNs now) {
  last_.mode = mode_.load(std::memory_order_acquire);
  if (rate_window_start_ == 0) rate_window_start_ = now;
  ++rate_window_ticks_;
  if (now - rate_window_start_ >= kNsPerSecond) {
    tick_rate_hz_ = static_cast<double>(rate_window_ticks_) / nsToSeconds(now - rate_window_start_);
    rate_window_start_ = now;
    rate_window_ticks_ = 0;
  }
  StatusSnapshot& s = snapshots_.writeSlot();
  s.tick = last_;
  s.tick_rate_hz = tick_rate_hz_;
  if (floating_) {
    const Eigen::Quaterniond q = eulerZyxToQuaternion(Eigen::Vector3d(q_.segment<3>(3)));
    s.base_orientation = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  }
  static const std::string kNoFault;
  copyMessage(s.message, sizeof(s.message), fault_ ? fault_message_ : kNoFault);
  snapshots_.publish();
}

// ---- status ----

void TeleopServer::fillStatus(tether_RobotStatus& status) {
  const TimeNs now = clock_.now();
  const StatusSnapshot& s = snapshots_.latest();
  status.seq = ++status_seq_;
  status.stamp_ns = now;
  switch (s.tick.mode) {
    case ServerMode::kRunning:
      status.mode = tether_ROBOT_MODE_RUNNING;
      break;
    case ServerMode::kHold:
    case ServerMode::kPostureHold:
      status.mode = tether_ROBOT_MODE_HOLD;
      break;
    case ServerMode::kDamping:
      status.mode = tether_ROBOT_MODE_FAULT;
      break;
  }
  status.controller_mode = wireMode(settings_.teleop.mpc.mode);
  toPose(s.tick.ee_position, Eigen::Quaterniond::Identity(), status.ee_pose_world);
  toPose(s.tick.base_position,
         Eigen::Quaterniond(s.base_orientation(0), s.base_orientation(1), s.base_orientation(2),
                            s.base_orientation(3)),
         status.base_pose_world);
  if (mpc_) {
    const std::uint64_t published = mpc_->numPublished();
    if (status_window_start_ == 0) {
      status_window_start_ = now;
      status_calls_seen_ = published;
    } else if (now - status_window_start_ >= kNsPerSecond) {
      mpc_rate_hz_ = static_cast<double>(published - status_calls_seen_) /
                     nsToSeconds(now - status_window_start_);
      status_window_start_ = now;
      status_calls_seen_ = published;
    }
    status.mpc_solve_time_s = mpc_->lastRecord().solve_time;
  }
  status.mpc_rate_hz = mpc_rate_hz_;
  status.policy_age_s = std::isfinite(s.tick.policy_age) ? s.tick.policy_age : -1.0;
  {
    std::lock_guard<std::mutex> lock(rx_mutex_);
    target_metrics_.update(now);
    target_metrics_.snapshot().toWire(status.target_link);
    validator_.rejects().toWire(status.target_rejects);
  }
  std::string message = s.message;
  if (message.empty() && s.tick.mode == ServerMode::kPostureHold) message = "no usable MPC policy";
  if (message.empty() && s.tick.mode == ServerMode::kDamping) message = "e-stop engaged";
  if (message.empty() && !s.tick.have_state) message = "waiting for the robot state";
  if (message.empty()) message = holdReasonName(s.tick.hold_reason);
  copyMessage(status.message, sizeof(status.message), message);
}

}  // namespace tether
