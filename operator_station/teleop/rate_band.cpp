#include "operator_station/teleop/rate_band.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tether {

const char* RateBandParameters::problem() const {
  if (!(workspace_radius_m > 0.0)) return "workspace_radius_m must be > 0";
  if (!(band_fraction > 0.0 && band_fraction < 1.0)) return "band_fraction must be in (0, 1)";
  if (!(max_speed_m_s > 0.0)) return "max_speed_m_s must be > 0";
  if (!(max_accel_m_s2 > 0.0)) return "max_accel_m_s2 must be > 0";
  if (!(band_stiffness_n_per_m >= 0.0)) return "band_stiffness_n_per_m must be >= 0";
  if (!(hysteresis_m >= 0.0 && hysteresis_m < band_fraction * workspace_radius_m / 2)) {
    return "hysteresis_m must be >= 0 and below half the band's width";
  }
  return "";
}

RateBand::RateBand(RateBandParameters parameters) : parameters_(parameters) {
  if (const char* p = parameters_.problem(); p[0] != '\0') {
    throw std::invalid_argument(std::string("rate band: ") + p);
  }
  inner_radius_ = parameters_.workspace_radius_m * (1.0 - parameters_.band_fraction);
}

const RateBandOutput& RateBand::update(const Eigen::Vector3d& x_h, const Eigen::Vector3d& v_h,
                                       const Eigen::Matrix3d& device_to_robot, bool engaged,
                                       double dt) {
  const Eigen::Vector3d x_r = device_to_robot * x_h;
  const Eigen::Vector3d v_r = device_to_robot * v_h;
  const Eigen::Vector2d p = x_r.head<2>();
  const double rho = p.norm();
  const double depth = rho - inner_radius_;
  output_.depth_m = depth;
  const bool active = parameters_.enabled && engaged;
  if (!active) {
    output_.in_band = false;
  } else if (output_.in_band) {
    output_.in_band = depth > -parameters_.hysteresis_m;
  } else {
    output_.in_band = depth > parameters_.hysteresis_m;
  }

  BaseCommand goal;
  Eigen::Vector3d force_r = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_r = x_r;
  Eigen::Vector3d hand_v_r = v_r;
  // The spring and the clamp act from r_in on (continuous there); the base moves once in the band.
  if (active && depth > 0.0) {
    const Eigen::Vector2d n = p / rho;
    const double band_width = parameters_.workspace_radius_m - inner_radius_;
    if (output_.in_band) {
      goal.velocity_robot =
          n * (parameters_.max_speed_m_s * std::min(depth, band_width) / band_width);
    }
    force_r.head<2>() = -parameters_.band_stiffness_n_per_m * depth * n;
    hand_r.head<2>() = n * inner_radius_;
    const double outward = v_r.head<2>().dot(n);
    if (outward > 0.0) hand_v_r.head<2>() -= outward * n;
  }
  output_.command = rateLimited(output_.command, goal, parameters_.max_accel_m_s2,
                                parameters_.max_accel_m_s2, dt);
  output_.force_h = device_to_robot.transpose() * force_r;
  output_.hand_h = device_to_robot.transpose() * hand_r;
  output_.hand_velocity_h = device_to_robot.transpose() * hand_v_r;
  return output_;
}

}  // namespace tether
