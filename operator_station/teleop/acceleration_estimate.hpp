#pragma once
// The target acceleration a_d of a device that measures none: its velocity differentiated (a
// backward difference, half a tick late) and low-passed (first order, cutoff f_c), so a_d lags the
// hand by delaySeconds() = dt (1 - alpha) / alpha + dt / 2, alpha = 1 - exp(-2 pi f_c dt): about
// 1 / (2 pi f_c) (15.9 ms at 10 Hz). Exact for a velocity that is a ramp of the acceleration.

#include <cmath>
#include <stdexcept>

#include <Eigen/Core>

namespace tether {

class AccelerationEstimate {
 public:
  AccelerationEstimate(double dt, double cutoff_hz)
      : dt_(dt), alpha_(1.0 - std::exp(-2.0 * M_PI * cutoff_hz * dt)) {
    if (!(dt > 0) || !(cutoff_hz > 0)) {
      throw std::invalid_argument("acceleration estimate: dt and cutoff must be > 0");
    }
  }

  /// The estimate after this tick's velocity (the first call starts at rest).
  const Eigen::Vector3d& update(const Eigen::Vector3d& velocity) {
    if (started_) a_ += alpha_ * ((velocity - last_v_) / dt_ - a_);
    last_v_ = velocity;
    started_ = true;
    return a_;
  }
  /// Restarts from rest (the clutch engaged again: no derivative across the gap).
  void reset() {
    started_ = false;
    a_.setZero();
  }
  /// How late the estimate is on a slowly changing acceleration (s).
  double delaySeconds() const { return dt_ * (1.0 - alpha_) / alpha_ + 0.5 * dt_; }
  const Eigen::Vector3d& value() const { return a_; }

 private:
  double dt_, alpha_;
  bool started_ = false;
  Eigen::Vector3d last_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ = Eigen::Vector3d::Zero();
};

}  // namespace tether
