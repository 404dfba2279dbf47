#pragma once
// The "bubble" of Dominjon et al. (2005) for a legged robot's base: position control inside the
// device's workspace, rate control in a band at its edge. In F_r, the hand's horizontal
// excursion rho = |P_xy R_rh x_h| beyond the inner radius r_in = R (1 - band_fraction) drives the
// base at max_speed * (rho - r_in) / (R - r_in) along it, and a spring of band_stiffness pushes the
// hand back towards r_in, so the hand feels that it is in the band. Meanwhile the position coupling
// sees the hand held at r_in (its horizontal part clamped, and the outward part of its velocity
// removed): the target does not reach further, it rides along with the base. Vertical excursion
// never drives the base. The spring and the clamp act from r_in on; the base moves once the band
// is entered (rho > r_in + hysteresis) until it is left (rho < r_in - hysteresis).
// With the clutch released the band is off: no force, and the command returns to zero.

#include <Eigen/Core>

#include "operator_station/teleop/base_command.hpp"

namespace tether {

struct RateBandParameters {
  bool enabled = false;
  double workspace_radius_m = 0.075;  // R: the device's (DeviceSpecs::workspace_radius_m)
  double band_fraction = 0.25;        // the outer quarter of R is the band
  double max_speed_m_s = 0.3;         // the base's speed with the hand at R
  double max_accel_m_s2 = 0.6;        // the command's rate limit
  double band_stiffness_n_per_m = 150.0;
  double hysteresis_m = 0.002;

  /// "" when valid, else what is wrong (naming the field).
  const char* problem() const;
};

struct RateBandOutput {
  BaseCommand command;                                // in F_r (yaw rate 0: the band translates)
  Eigen::Vector3d force_h = Eigen::Vector3d::Zero();  // the band's spring on the hand, F_h
  Eigen::Vector3d hand_h = Eigen::Vector3d::Zero();   // the hand the coupling sees, F_h
  Eigen::Vector3d hand_velocity_h = Eigen::Vector3d::Zero();
  bool in_band = false;
  double depth_m = 0.0;  // rho - r_in (negative inside)
};

class RateBand {
 public:
  /// Throws std::invalid_argument with RateBandParameters::problem().
  explicit RateBand(RateBandParameters parameters);

  /// One haptic tick: the hand x_h, v_h (F_h), R_rh (device axes to F_r), the clutch, dt [s].
  const RateBandOutput& update(const Eigen::Vector3d& x_h, const Eigen::Vector3d& v_h,
                               const Eigen::Matrix3d& device_to_robot, bool engaged, double dt);

  const RateBandOutput& output() const { return output_; }
  const RateBandParameters& parameters() const { return parameters_; }
  double innerRadius() const { return inner_radius_; }

 private:
  RateBandParameters parameters_;
  double inner_radius_ = 0.0;
  RateBandOutput output_;
};

}  // namespace tether
