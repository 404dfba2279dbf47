#include "robot_server/wbc/safe_stop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/model/kinematics.hpp"

namespace tether {

namespace {

constexpr double kMinimumJerkPeakRate = 1.875;  // max of d/dtau (10 tau^3 - 15 tau^4 + 6 tau^5)
constexpr int kRestIterations = 40;
constexpr double kRestDamping = 1e-8;    // m^2, of the damped least squares
constexpr double kRestTolerance = 1e-4;  // m: the feet where they were
constexpr int kRestAttempts = 3;         // halving the drop each time the legs cannot reach

double minimumJerk(double tau) {
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

double minimumJerkRate(double tau) {
  return 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

}  // namespace

const char* stopPhaseName(StopPhase phase, bool legged) {
  switch (phase) {
    case StopPhase::kOff:
      return "off";
    case StopPhase::kHolding:
      return legged ? "holding stance" : "holding posture";
    case StopPhase::kLowering:
      return "lowering to rest";
    case StopPhase::kResting:
      return "lowered to rest";
    case StopPhase::kStandingUp:
      return "standing up";
  }
  return "unknown";
}

SafeStop::SafeStop(const RobotModel& model, std::vector<int> foot_frames, SafeStopSettings settings)
    : model_(model),
      feet_(std::move(foot_frames)),
      settings_(settings),
      nb_(model.num_base_dofs),
      nj_(model.nv - model.num_base_dofs),
      data_(model),
      ldlt_(3 * static_cast<int>(feet_.size())) {
  if (!(settings_.rest_speed > 0.0) || !(settings_.rest_height_fraction > 0.0) ||
      !(settings_.rest_height_fraction <= 1.0) || !(settings_.lower_after_s >= 0.0)) {
    throw std::invalid_argument(
        "SafeStop: rest_speed > 0, rest_height_fraction in (0, 1], lower_after_s >= 0 required");
  }
  if (!feet_.empty() && model.base_type != BaseType::kFloating) {
    throw std::invalid_argument("SafeStop: feet given for a fixed-base model");
  }
  const int rows = 3 * static_cast<int>(feet_.size());
  q_stand_.setZero(model.nq);
  q_rest_.setZero(model.nq);
  q_.setZero(model.nq);
  v_.setZero(model.nv);
  J_.setZero(rows, nj_);
  JJt_.setZero(rows, rows);
  error_.setZero(rows);
  y_.setZero(rows);
  dq_.setZero(nj_);
  feet_world_.setZero(3, static_cast<int>(feet_.size()));
}

void SafeStop::engage(const Eigen::VectorXd& q, double t) {
  if (phase_ == StopPhase::kOff) {
    q_stand_ = q;
    q_rest_ = q;
    s_ = 0.0;
    drop_ = 0.0;
    if (!feet_.empty()) {
      forwardKinematics(model_, data_, q_stand_);
      updateFramePlacements(model_, data_);
      double feet_height = 0.0;
      for (std::size_t k = 0; k < feet_.size(); ++k) {
        feet_world_.col(static_cast<int>(k)) = data_.frame_placement[feet_[k]].translation;
        feet_height += feet_world_(2, static_cast<int>(k));
      }
      feet_height /= static_cast<double>(feet_.size());
      double drop = (1.0 - settings_.rest_height_fraction) * (q_stand_(2) - feet_height);
      for (int attempt = 0; attempt < kRestAttempts && drop > 1e-3; ++attempt, drop *= 0.5) {
        if (solveRestPose(drop)) {
          drop_ = drop;
          break;
        }
      }
      if (drop_ == 0.0) {
        q_rest_ = q_stand_;
        spdlog::warn("robot_server: safe stop: the legs cannot lower the base here; holding");
      }
      full_duration_ = kMinimumJerkPeakRate * drop_ / settings_.rest_speed;
    }
  }
  // Engaged again while standing up: hold where the reference is, lower from there later.
  released_ = false;
  engaged_at_ = t;
  phase_ = StopPhase::kHolding;
  update(t);
}

void SafeStop::release(double t) {
  if (phase_ == StopPhase::kOff) return;
  released_ = true;
  if (s_ <= 0.0) {
    phase_ = StopPhase::kOff;
    return;
  }
  beginSegment(s_, 0.0, t);
  phase_ = StopPhase::kStandingUp;
}

void SafeStop::beginSegment(double s_from, double s_to, double t) {
  s_from_ = s_from;
  s_to_ = s_to;
  segment_start_ = t;
  segment_duration_ = full_duration_ * std::abs(s_to - s_from);
}

StopPhase SafeStop::update(double t) {
  if (phase_ == StopPhase::kOff) return phase_;
  double s_rate = 0.0;
  if (phase_ == StopPhase::kHolding && !released_ && drop_ > 0.0 && s_ < 1.0 &&
      t >= engaged_at_ + settings_.lower_after_s) {
    beginSegment(s_, 1.0, t);
    phase_ = StopPhase::kLowering;
  }
  if (phase_ == StopPhase::kLowering || phase_ == StopPhase::kStandingUp) {
    const double tau = segment_duration_ > 0.0
                           ? std::clamp((t - segment_start_) / segment_duration_, 0.0, 1.0)
                           : 1.0;
    s_ = s_from_ + (s_to_ - s_from_) * minimumJerk(tau);
    if (tau < 1.0) s_rate = (s_to_ - s_from_) * minimumJerkRate(tau) / segment_duration_;
    if (tau >= 1.0) {
      s_ = s_to_;
      phase_ = phase_ == StopPhase::kLowering ? StopPhase::kResting : StopPhase::kOff;
    }
  }
  q_ = q_stand_ + s_ * (q_rest_ - q_stand_);
  v_ = s_rate * (q_rest_ - q_stand_);  // nq = nv: the base's coordinates are its velocities'
  return phase_;
}

bool SafeStop::solveRestPose(double drop) {
  q_rest_ = q_stand_;
  q_rest_(2) -= drop;
  const int nf = static_cast<int>(feet_.size());
  double worst = 0.0;
  for (int iteration = 0; iteration <= kRestIterations; ++iteration) {
    forwardKinematics(model_, data_, q_rest_);
    updateFramePlacements(model_, data_);
    for (int k = 0; k < nf; ++k) {
      error_.segment<3>(3 * k) = feet_world_.col(k) - data_.frame_placement[feet_[k]].translation;
      J_.middleRows<3>(3 * k) = frameJacobian(model_, data_, feet_[k]).topRows<3>().rightCols(nj_);
    }
    worst = error_.cwiseAbs().maxCoeff();
    if (worst < 1e-9 || iteration == kRestIterations) break;
    // Damped least squares on the joints (the arm's columns are zero: it keeps its posture).
    JJt_.noalias() = J_ * J_.transpose();
    JJt_.diagonal().array() += kRestDamping;
    ldlt_.compute(JJt_);
    y_ = ldlt_.solve(error_);
    dq_.noalias() = J_.transpose() * y_;
    for (int j = 0; j < nj_; ++j) {
      const JointLimits& limits = model_.joint_limits[j];
      double& q_j = q_rest_(nb_ + j);
      q_j += dq_(j);
      if (limits.lower < limits.upper) q_j = std::clamp(q_j, limits.lower, limits.upper);
    }
  }
  return worst < kRestTolerance;
}

}  // namespace tether
