#include "operator_station/human/human_operator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tether {

HumanOperatorModel::HumanOperatorModel(HandParameters hand,
                                       std::unique_ptr<IntendedTrajectory> trajectory)
    : hand_(hand), trajectory_(std::move(trajectory)) {
  if (!trajectory_) throw std::invalid_argument("human operator model: no intended trajectory");
  if (!(hand_.mass_kg >= 0) || !(hand_.stiffness_n_per_m > 0) || !(hand_.damping_ns_per_m >= 0)) {
    throw std::invalid_argument(
        "human operator model: hand mass >= 0, stiffness > 0, damping >= 0");
  }
}

HumanOperatorModel::HumanOperatorModel(HandParameters hand, PushParameters push)
    : hand_(hand), push_(push) {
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

Eigen::Vector3d HumanOperatorModel::force(double t, const Eigen::Vector3d& x,
                                          const Eigen::Vector3d& v,
                                          const Eigen::Vector3d& felt_force) {
  const double k = hand_.stiffness_n_per_m;
  const double d = hand_.damping_ns_per_m;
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

bool HumanOperatorModel::clutchHeld(double t) const {
  return trajectory_ ? trajectory_->sample(t).clutch : true;
}

double HumanOperatorModel::duration() const {
  return trajectory_ ? trajectory_->duration() : std::numeric_limits<double>::infinity();
}

}  // namespace tether
