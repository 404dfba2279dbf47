#include "operator_station/human/human_operator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tether {

namespace {

void checkHand(const HandParameters& h) {
  if (!(h.mass_kg >= 0) || !(h.stiffness_n_per_m > 0) || !(h.damping_ns_per_m >= 0)) {
    throw std::invalid_argument(
        "human operator model: hand mass >= 0, stiffness > 0, damping >= 0");
  }
  if (!(h.grip_min > 0) || !(h.grip_max >= h.grip_min) || !(h.grip_period_s > 0)) {
    throw std::invalid_argument(
        "human operator model: grip 0 < grip_min <= grip_max, grip_period_s > 0");
  }
}

// Three incommensurate slow components around the grip's period.
constexpr std::array<double, 3> kGripFrequencyFactors = {1.0, 1.618, 0.618};

}  // namespace

HandParameters humanArmHand(std::uint64_t grip_seed) {
  HandParameters h;
  h.mass_kg = 0.55;
  h.damping_ns_per_m = 6.5;
  h.stiffness_n_per_m = 135.0;
  h.grip_min = 1.0;
  h.grip_max = 3.0;
  h.grip_period_s = 1.5;
  h.grip_seed = grip_seed;
  return h;
}

HumanOperatorModel::HumanOperatorModel(HandParameters hand,
                                       std::unique_ptr<IntendedTrajectory> trajectory)
    : hand_(hand), trajectory_(std::move(trajectory)) {
  if (!trajectory_) throw std::invalid_argument("human operator model: no intended trajectory");
  checkHand(hand_);
  std::uint64_t x = hand_.grip_seed * 0x9E3779B97F4A7C15ull + 1;
  for (double& phase : grip_phase_) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    phase = 2.0 * M_PI * static_cast<double>(x % 100000) / 100000.0;
  }
}

double HumanOperatorModel::gripFactor(double t) const {
  if (hand_.grip_max == hand_.grip_min) return hand_.grip_min;
  double wave = 0.0;
  for (std::size_t k = 0; k < grip_phase_.size(); ++k) {
    wave +=
        std::sin(2.0 * M_PI * kGripFrequencyFactors[k] * t / hand_.grip_period_s + grip_phase_[k]);
  }
  const double unit = 0.5 + wave / (2.0 * static_cast<double>(grip_phase_.size()));  // [0, 1]
  return hand_.grip_min + (hand_.grip_max - hand_.grip_min) * unit;
}

HumanOperatorModel::HumanOperatorModel(HandParameters hand, PushParameters push)
    : hand_(hand), push_(push) {
  checkHand(hand_);
  if (!(push.direction.norm() > 0))
    throw std::invalid_argument("approach-and-push: direction must be non-zero");
  push_->direction.normalize();
  if (!(push.approach_speed_m_s > 0) || !(push.target_force_n > 0) || !(push.ramp_s > 0)) {
    throw std::invalid_argument("approach-and-push: speed, target force and ramp must be > 0");
  }
}

Eigen::Vector3d HumanOperatorModel::intendedPosition(double t) const {
  if (trajectory_) return trajectory_->sample(t).position;
  if (contact_time_) return contact_position_;
  return push_->direction *
         std::min(push_->max_travel_m, push_->approach_speed_m_s * std::max(0.0, t));
}

IntendedSample HumanOperatorModel::intended(double t) const {
  if (trajectory_) return trajectory_->sample(t);
  IntendedSample s;
  s.position = intendedPosition(t);
  const bool travelling =
      !contact_time_ && push_->approach_speed_m_s * std::max(0.0, t) < push_->max_travel_m;
  if (travelling) s.velocity = push_->direction * push_->approach_speed_m_s;
  return s;
}

Eigen::Vector3d HumanOperatorModel::force(double t, const Eigen::Vector3d& x,
                                          const Eigen::Vector3d& v,
                                          const Eigen::Vector3d& felt_force) {
  const double grip = gripFactor(t);
  const double k = grip * hand_.stiffness_n_per_m;
  const double d = grip * hand_.damping_ns_per_m;
  if (trajectory_) {
    const IntendedSample s = trajectory_->sample(t);
    return k * (s.position - x) + d * (s.velocity - v);
  }
  const Eigen::Vector3d& n = push_->direction;
  if (!contact_time_ && -felt_force.dot(n) > push_->contact_threshold_n) {
    contact_time_ = t;
    contact_position_ = x;
  }
  if (!contact_time_) {
    const bool travelling = push_->approach_speed_m_s * t < push_->max_travel_m;
    const Eigen::Vector3d v_int =
        travelling ? Eigen::Vector3d(n * push_->approach_speed_m_s) : Eigen::Vector3d::Zero();
    return k * (intendedPosition(t) - x) + d * (v_int - v);
  }
  // In contact: hold the lateral position, push along n with a ramped target force, damp motion.
  const Eigen::Vector3d lateral_error = (contact_position_ - x) - n * n.dot(contact_position_ - x);
  const double ramp = std::clamp((t - *contact_time_) / push_->ramp_s, 0.0, 1.0);
  return k * lateral_error - d * v + n * (push_->target_force_n * ramp);
}

Eigen::Vector3d HumanOperatorModel::torque(double t, const Eigen::Quaterniond& q,
                                           const Eigen::Vector3d& w) const {
  if (!twist_) return Eigen::Vector3d::Zero();
  const TwistParameters& p = *twist_;
  const bool turning = t >= p.start_s && t < p.start_s + p.duration_s;
  const double angle_intended = p.rate_rad_s * std::clamp(t - p.start_s, 0.0, p.duration_s);
  const Eigen::Quaterniond intended(Eigen::AngleAxisd(angle_intended, p.axis));
  const Eigen::AngleAxisd error(intended * q.conjugate());  // in F_h
  const double angle = error.angle() > M_PI ? error.angle() - 2.0 * M_PI : error.angle();
  const Eigen::Vector3d w_intended =
      turning ? Eigen::Vector3d(p.rate_rad_s * p.axis) : Eigen::Vector3d::Zero();
  return p.stiffness_nm_per_rad * angle * error.axis() + p.damping_nms_per_rad * (w_intended - w);
}

bool HumanOperatorModel::clutchHeld(double t) const {
  return trajectory_ ? trajectory_->sample(t).clutch : true;
}

double HumanOperatorModel::duration() const {
  return trajectory_ ? trajectory_->duration() : std::numeric_limits<double>::infinity();
}

}  // namespace tether
