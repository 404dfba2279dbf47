#include "robot_server/server/target_governor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include <Eigen/Geometry>

#include "common/rotations.hpp"

namespace tether {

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
    case HoldReason::kEstop:
      return "e-stop";
  }
  return "unknown";
}

namespace {

Eigen::Matrix3d yawRotation(const YawFrame& frame) {
  return Eigen::AngleAxisd(frame.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Where the segment p + s d, s in [0, 1], enters the box [lo, hi] (slabs): s, 0 when p is in
/// it; nullopt when it misses.
std::optional<double> segmentEntry(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                                   const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double enter = 0.0, leave = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (d(i) == 0.0) {
      if (p(i) < lo(i) || p(i) > hi(i)) return std::nullopt;
      continue;
    }
    double a = (lo(i) - p(i)) / d(i), b = (hi(i) - p(i)) / d(i);
    if (a > b) std::swap(a, b);
    enter = std::max(enter, a);
    leave = std::min(leave, b);
    if (enter > leave) return std::nullopt;
  }
  return enter;
}

}  // namespace

TargetGovernor::TargetGovernor(const SafetySettings& safety, bool shape_extras,
                               const Eigen::Matrix3d& rotation_ref,
                               const TargetPassivity& passivity)
    : safety_((safety.validate(), safety)),
      shape_extras_(shape_extras),
      rotation_ref_(rotation_ref),
      warn_throttle_(secondsToNs(safety.log_interval_s)),
      tick_s_(passivity.tick_s) {
  if (passivity.layer == PassivityLayer::kTwoPort) {
    two_port_.emplace(passivity.two_port, newEnergySession());
  }
}

EnergyPacket TargetGovernor::energyPacket() const {
  return two_port_ ? two_port_->packet() : EnergyPacket{};
}

const AppliedTarget& TargetGovernor::update(const ReceivedTarget* newest, HoldReason forced,
                                            TimeNs now, const Eigen::Vector3d& ee_position,
                                            const YawFrame& frame,
                                            const Eigen::Vector3d& contact_force,
                                            const Eigen::Vector3d& contact_torque) {
  applied_.entered_hold = false;
  applied_.clamped = false;
  applied_.passivity_limited = false;
  if (newest != nullptr) {
    target_ = *newest;
    have_target_ = true;
    if (two_port_ && target_.sample.energy.session != 0) {
      two_port_->receive(target_.sample.energy, now);
    }
  }
  applied_.operator_walks = have_target_ && target_.sample.walk_enabled;
  const HoldReason reason = holdReason(forced, now);
  if (reason != HoldReason::kNone) {
    applied_.base_command.setZero();
    hold(reason, now, ee_position);
    if (two_port_) two_port_->stop();
    applied_.drift.setZero();
    return applied_;
  }
  Eigen::Vector3d x = target_.sample.x_d;
  Eigen::Vector3d v = target_.sample.v_d;
  clampToWorkspace(frame, now, x, v);
  resume(now);
  const double s = blend(now, x, v);
  applyPassivity(contact_force, x, v);
  keepOutOfObstacle(ee_position, now, x, v);
  TargetState& state = applied_.state;
  state.x_d = x;
  state.v_d = v;
  if (shape_extras_) {
    const bool as_sent = !applied_.clamped && s == 1.0 && !applied_.passivity_limited;
    state.extras = operatorExtras(frame, as_sent, s, now);
    applyRotationPassivity(contact_torque, state.extras);
  }
  applied_.base_command << target_.sample.base_velocity_robot, target_.sample.base_yaw_rate;
  applied_.seq = target_.sample.seq;
  applied_.stamp = target_.sample.stamp_ns;
  applied_.received = target_.received;
  return applied_;
}

void TargetGovernor::applyPassivity(const Eigen::Vector3d& contact_force, Eigen::Vector3d& x,
                                    Eigen::Vector3d& v) {
  if (!two_port_) return;
  const std::uint64_t session = target_.sample.energy.session;
  if (session == 0) {
    // An operator without the two-port layer sends no energy: there is no budget to hold the
    // robot to, so its target passes as it is (contact is not passivity-controlled here).
    if (!said_no_energy_) {
      spdlog::warn(
          "robot_server: the operator sends no passivity energy (its layer is not two_port): its "
          "target is followed without the robot side of the two-port layer");
    }
    said_no_energy_ = true;
    two_port_->stop();
    applied_.drift.setZero();
    return;
  }
  said_no_energy_ = false;
  const RobotPortTick tick = two_port_->update(x, v, contact_force, tick_s_);
  x = tick.x;
  v = tick.v;
  applied_.drift = tick.drift;
  applied_.passivity_limited = tick.limited;
}

void TargetGovernor::applyRotationPassivity(const Eigen::Vector3d& contact_torque,
                                            TargetExtras& extras) {
  if (!two_port_ || target_.sample.energy.session == 0) return;  // applyPassivity said why
  // theta_d = Log(R_d R_ref'): the rotations between ticks and the drift are R_ref's alike.
  const RobotRotationTick tick =
      two_port_->updateRotation(so3Exp(extras.theta_d), extras.omega_d, contact_torque, tick_s_);
  extras.theta_d = so3Log(tick.R);
  extras.omega_d = tick.omega;
  applied_.passivity_limited = applied_.passivity_limited || tick.limited;
}

HoldReason TargetGovernor::holdReason(HoldReason forced, TimeNs now) const {
  if (forced != HoldReason::kNone) return forced;
  if (!have_target_) return HoldReason::kNoOperator;
  if (now - target_.received > secondsToNs(safety_.target_deadline_s)) {
    return HoldReason::kTargetSilent;
  }
  if (!target_.sample.clutch_engaged) return HoldReason::kClutchReleased;
  return HoldReason::kNone;
}

void TargetGovernor::hold(HoldReason reason, TimeNs now, const Eigen::Vector3d& ee_position) {
  TargetState& state = applied_.state;
  if (applied_.hold_reason == HoldReason::kNone || !hold_started_) {
    hold_x_ = ee_position;
    hold_v_ = state.v_d;
    hold_since_ = now;
    blending_ = false;
    hold_started_ = true;
    applied_.entered_hold = true;
    spdlog::info("robot_server: hold ({}), x_d frozen at [{:.3f}, {:.3f}, {:.3f}]",
                 holdReasonName(reason), hold_x_.x(), hold_x_.y(), hold_x_.z());
  }
  applied_.hold_reason = reason;
  const double tau = safety_.hold_decay_s;
  if (tau <= 0.0) {
    state.v_d.setZero();
    state.x_d = hold_x_;
  } else {
    const double decay = std::exp(-nsToSeconds(now - hold_since_) / tau);
    state.v_d = hold_v_ * decay;
    state.x_d = hold_x_ + hold_v_ * (tau * (1.0 - decay));
  }
  // The orientation target stays where it was, without angular velocity or acceleration.
  state.extras.a_d.setZero();
  state.extras.omega_d.setZero();
}

void TargetGovernor::clampToWorkspace(const YawFrame& frame, TimeNs now, Eigen::Vector3d& x,
                                      Eigen::Vector3d& v) {
  const Eigen::Matrix3d R_yaw = yawRotation(frame);
  Eigen::Vector3d x_r, v_r;
  if (target_.sample.frame == TargetFrame::kRobotYaw) {
    x_r = x;
    v_r = v;
  } else {
    x_r = R_yaw.transpose() * (x - frame.origin);
    v_r = R_yaw.transpose() * v;
  }
  bool clamped = false;
  for (int i = 0; i < 3; ++i) {
    const double lo = safety_.workspace_min_robot(i), hi = safety_.workspace_max_robot(i);
    if (x_r(i) < lo || x_r(i) > hi) {
      x_r(i) = std::clamp(x_r(i), lo, hi);
      v_r(i) = 0.0;
      clamped = true;
    }
  }
  if (v_r.norm() > safety_.max_target_speed) {
    v_r *= safety_.max_target_speed / v_r.norm();
    clamped = true;
  }
  x = frame.origin + R_yaw * x_r;
  v = R_yaw * v_r;
  applied_.clamped = clamped;
  if (clamped && warn_throttle_.allow(now)) {
    spdlog::warn("robot_server: target #{} clamped to the workspace / speed limit",
                 target_.sample.seq);
  }
}

void TargetGovernor::keepOutOfObstacle(const Eigen::Vector3d& ee_position, TimeNs now,
                                       Eigen::Vector3d& x, Eigen::Vector3d& v) {
  applied_.obstacle_held = false;
  if (!safety_.obstacle_enabled) return;
  const Eigen::Vector3d& wall_lo = safety_.obstacle_min_world;
  const Eigen::Vector3d& wall_hi = safety_.obstacle_max_world;
  const Eigen::Vector3d lo = wall_lo.array() - safety_.obstacle_margin_m;
  const Eigen::Vector3d hi = wall_hi.array() + safety_.obstacle_margin_m;
  const bool ee_inside = (ee_position.array() > wall_lo.array()).all() &&
                         (ee_position.array() < wall_hi.array()).all();
  if (!ee_inside) said_inside_obstacle_ = false;  // said again the next time it is found inside
  const Eigen::Vector3d d = x - ee_position;
  const std::optional<double> enter = segmentEntry(ee_position, d, lo, hi);
  if (!enter) return;
  if (*enter > 0.0) {
    x = ee_position + *enter * d;  // where the line from the hand enters the margin
  } else {
    // The hand is in the margin already (it tracks the held target on its face): hold the target
    // on the margin's nearest face while it would go deeper or through the obstacle.
    const bool inside = (x.array() > lo.array()).all() && (x.array() < hi.array()).all();
    if (!inside && !segmentEntry(ee_position, d, wall_lo, wall_hi)) return;
    if (ee_inside) {
      if (!said_inside_obstacle_) {
        spdlog::warn(
            "robot_server: the end effector ({:.3f}, {:.3f}, {:.3f}) is inside the obstacle "
            "(safety.obstacle_*_world): its target is not held off it",
            ee_position.x(), ee_position.y(), ee_position.z());
      }
      said_inside_obstacle_ = true;
      return;
    }
    x = ee_position;
    int axis = 0;
    double depth = std::numeric_limits<double>::infinity(), face = 0.0;
    for (int i = 0; i < 3; ++i) {
      for (const double f : {lo(i), hi(i)}) {
        if (std::abs(ee_position(i) - f) >= depth) continue;
        depth = std::abs(ee_position(i) - f);
        face = f;
        axis = i;
      }
    }
    x(axis) = face;
  }
  v.setZero();
  applied_.obstacle_held = true;
  applied_.clamped = true;
  if (warn_throttle_.allow(now)) {
    spdlog::warn(
        "robot_server: target #{} held at ({:.3f}, {:.3f}, {:.3f}), outside the obstacle "
        "(safety.obstacle_*_world)",
        target_.sample.seq, x.x(), x.y(), x.z());
  }
}

void TargetGovernor::resume(TimeNs now) {
  if (applied_.hold_reason == HoldReason::kNone) return;
  blending_ = safety_.resume_blend_s > 0.0;
  blend_since_ = now;
  blend_from_ = applied_.state.x_d;
  theta_blend_from_ = applied_.state.extras.theta_d;
  applied_.hold_reason = HoldReason::kNone;
  spdlog::info("robot_server: following the operator again (target #{})", target_.sample.seq);
}

double TargetGovernor::blend(TimeNs now, Eigen::Vector3d& x, Eigen::Vector3d& v) {
  if (!blending_) return 1.0;
  const double alpha = nsToSeconds(now - blend_since_) / safety_.resume_blend_s;
  if (alpha >= 1.0) {
    blending_ = false;
    return 1.0;
  }
  const double s = alpha * alpha * (3.0 - 2.0 * alpha);
  x = blend_from_ + s * (x - blend_from_);
  v *= s;
  return s;
}

bool TargetGovernor::clampOrientation(TargetExtras& extras) const {
  bool clamped = false;
  const double angle = extras.theta_d.norm();
  if (angle > safety_.max_orientation_angle_rad) {
    // theta_d is the turn from the nominal orientation: shortened along the same geodesic, and
    // held there (no angular velocity) as a position held at the workspace's face.
    extras.theta_d *= safety_.max_orientation_angle_rad / angle;
    extras.omega_d.setZero();
    clamped = true;
  }
  const double speed = extras.omega_d.norm();
  if (speed > safety_.max_target_angular_speed) {
    extras.omega_d *= safety_.max_target_angular_speed / speed;
    clamped = true;
  }
  return clamped;
}

TargetExtras TargetGovernor::operatorExtras(const YawFrame& frame, bool as_sent, double s,
                                            TimeNs now) {
  // mpc.augment_*: a_d only while the sample is followed as sent (dropped when clamped or
  // blending); the orientation blends in along the geodesic from the held one, omega_d alike.
  const TargetSample& op = target_.sample;
  const Eigen::Matrix3d R_f =
      op.frame == TargetFrame::kRobotYaw ? yawRotation(frame) : Eigen::Matrix3d::Identity();
  TargetExtras extras =
      targetExtras(rotation_ref_, op.has_acceleration && as_sent, R_f * op.a_d, op.has_orientation,
                   Eigen::Quaterniond(R_f) * op.orientation_d, R_f * op.omega_d);
  if (op.has_orientation && clampOrientation(extras)) {
    extras.a_d.setZero();
    if (!applied_.clamped && warn_throttle_.allow(now)) {
      spdlog::warn(
          "robot_server: target #{} orientation clamped to {:.2f} rad from the nominal / "
          "{:.1f} rad/s",
          op.seq, safety_.max_orientation_angle_rad, safety_.max_target_angular_speed);
    }
    applied_.clamped = true;
  }
  if (s < 1.0) {
    const Eigen::Matrix3d R_from = so3Exp(theta_blend_from_);
    const Eigen::Matrix3d R_op = so3Exp(extras.theta_d);
    extras.theta_d = so3Log(so3Exp(s * so3Log(R_op * R_from.transpose())) * R_from);
    extras.omega_d *= s;
  }
  return extras;
}

}  // namespace tether
