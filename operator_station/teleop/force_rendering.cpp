#include "operator_station/teleop/force_rendering.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tether {

const char* toString(RenderingState state) {
  switch (state) {
    case RenderingState::kWaitingForFeedback:
      return "waiting for feedback";
    case RenderingState::kWaitingForSmallForce:
      return "waiting for a small force";
    case RenderingState::kRamping:
      return "ramping in";
    case RenderingState::kActive:
      return "active";
    case RenderingState::kFading:
      return "fading (feedback lost)";
  }
  return "unknown";
}

ForceRenderingParameters defaultTorqueRendering() {
  ForceRenderingParameters p;
  p.scale = 0.15;
  p.deadband_n = 0.002;
  p.max_force_n = 0.5;
  p.engage_below_n = 0.05;
  return p;
}

ForceRenderer::ForceRenderer(ForceRenderingParameters parameters) : parameters_(parameters) {
  const auto& p = parameters_;
  if (!(p.scale >= 0) || !(p.lowpass_cutoff_hz >= 0) || !(p.deadband_n >= 0) ||
      !(p.max_force_n > 0) || !(p.engage_below_n > 0) || !(p.ramp_s > 0) ||
      !(p.feedback_timeout_s > 0) || !(p.fade_s > 0)) {
    throw std::invalid_argument(
        "force rendering: parameters must be non-negative (limits, times > 0)");
  }
}

const Eigen::Vector3d& ForceRenderer::update(double dt, const Eigen::Vector3d& force_device,
                                             double feedback_age_s) {
  const auto& p = parameters_;
  const bool fresh = feedback_age_s <= p.feedback_timeout_s;
  Eigen::Vector3d input = p.scale * force_device;
  if (!input.allFinite()) {
    ++non_finite_;
    input = filtered_;  // hold the last good value rather than act on garbage
  }
  if (p.lowpass_cutoff_hz > 0) {
    const double alpha = 1.0 - std::exp(-2.0 * M_PI * p.lowpass_cutoff_hz * dt);
    filtered_ += alpha * (input - filtered_);
  } else {
    filtered_ = input;
  }
  Eigen::Vector3d force = filtered_;
  const double magnitude = force.norm();
  force = magnitude > p.deadband_n
              ? Eigen::Vector3d(force * ((magnitude - p.deadband_n) / magnitude))
              : Eigen::Vector3d::Zero();
  if (force.norm() > p.max_force_n) force *= p.max_force_n / force.norm();

  switch (state_) {
    case RenderingState::kWaitingForFeedback:
      gain_ = 0.0;
      if (fresh) {
        state_ = engaged_once_ ? RenderingState::kRamping : RenderingState::kWaitingForSmallForce;
      }
      break;
    case RenderingState::kWaitingForSmallForce:
      gain_ = 0.0;
      if (!fresh)
        state_ = RenderingState::kWaitingForFeedback;
      else if (force.norm() < p.engage_below_n)
        state_ = RenderingState::kRamping;
      break;
    case RenderingState::kRamping:
      gain_ = std::min(1.0, gain_ + dt / p.ramp_s);
      if (!fresh)
        state_ = RenderingState::kFading;
      else if (gain_ >= 1.0)
        state_ = RenderingState::kActive;
      break;
    case RenderingState::kActive:
      engaged_once_ = true;
      if (!fresh) state_ = RenderingState::kFading;
      break;
    case RenderingState::kFading:
      gain_ = std::max(0.0, gain_ - dt / p.fade_s);
      if (fresh)
        state_ = RenderingState::kRamping;  // back before the fade ended: ramps up from here
      else if (gain_ <= 0.0)
        state_ = RenderingState::kWaitingForFeedback;  // re-engages through the ramp
      break;
  }
  output_ = gain_ * force;
  if (!output_.allFinite()) output_.setZero();
  return output_;
}

const char* toString(PassivityMethod method) {
  switch (method) {
    case PassivityMethod::kEnergyBounding:
      return "energy bounding";
    case PassivityMethod::kCappedDamper:
      return "capped damper";
    case PassivityMethod::kObserveOnly:
      return "observe only";
  }
  return "unknown";
}

PassivityController::PassivityController(double dt, double max_damping_ns_per_m,
                                         PassivityMethod method)
    : dt_(dt), max_damping_(max_damping_ns_per_m), method_(method) {
  if (!(dt > 0) || !(max_damping_ns_per_m >= 0)) {
    throw std::invalid_argument("passivity controller: dt must be > 0 and max damping >= 0");
  }
}

Eigen::Vector3d PassivityController::update(const Eigen::Vector3d& force_device,
                                            const Eigen::Vector3d& velocity) {
  alpha_ = 0.0;
  const double v2 = velocity.squaredNorm();
  // The energy the port would hold after this tick with the wanted force.
  const double wanted = energy_ - dt_ * force_device.dot(velocity);
  if (wanted < 0.0 && v2 > 0.0 && method_ != PassivityMethod::kObserveOnly) {
    if (method_ == PassivityMethod::kEnergyBounding) {
      // f = f_d - alpha v with f . v = E / dT exactly: E(k) = 0. f_d . v > E / dT >= 0, so alpha
      // only shrinks the component along v, down to E / (dT |v|) >= 0.
      alpha_ = -wanted / (dt_ * v2);
    } else {
      // The classic controller: dissipates the deficit observed with the wanted force, within
      // the cap.
      alpha_ = std::min(max_damping_, -wanted / (dt_ * v2));
    }
  }
  const Eigen::Vector3d force = force_device - alpha_ * velocity;
  if (alpha_ > 0.0) {
    dissipated_ += dt_ * alpha_ * v2;
    ++active_ticks_;
  }
  if (method_ == PassivityMethod::kEnergyBounding && alpha_ > 0.0) {
    energy_ = 0.0;  // exactly what the bound leaves (no rounding residue below zero)
  } else {
    energy_ -= dt_ * force.dot(velocity);
  }
  return force;
}

}  // namespace tether
