#include "operator_station/teleop/contact_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tether {

ContactShaping::ContactShaping(ContactShapingParameters parameters) : parameters_(parameters) {
  const auto& p = parameters_;
  if (!(p.phase_rad > 0) || !(p.min_round_trip_s >= 0) || !(p.contact_force_n > 0) ||
      !(p.release_hz > 0)) {
    throw std::invalid_argument(
        "contact shaping: phase_rad, contact_force_n, release_hz > 0, min_round_trip_s >= 0");
  }
}

void ContactShaping::update(const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d,
                            const Eigen::Vector3d& force, double round_trip_s, double dt,
                            Eigen::Vector3d& x, Eigen::Vector3d& v) {
  const auto& p = parameters_;
  const double f = force.norm();
  const bool shaping = p.enabled && round_trip_s > p.min_round_trip_s && f > p.contact_force_n &&
                       std::isfinite(f) && dt > 0;
  // The lag (sent - hand's) decays at the corner frequency; in contact its component along the
  // force also takes the hand's own motion, so the sent target follows the hand through the lag.
  const double corner_hz = shaping ? p.phase_rad / (2.0 * M_PI * round_trip_s) : p.release_hz;
  const double decay = std::exp(-2.0 * M_PI * corner_hz * std::max(dt, 0.0));
  lag_ *= decay;
  Eigen::Vector3d v_lag = Eigen::Vector3d::Zero();
  if (shaping) {
    const Eigen::Vector3d n = force / f;
    const double step = n.dot(v_d) * dt;  // the hand's motion along the force this tick
    lag_ -= n * step * decay;
    v_lag = -n * n.dot(v_d) - 2.0 * M_PI * corner_hz * lag_;
  } else {
    v_lag = -2.0 * M_PI * corner_hz * lag_;
  }
  x = x_d + lag_;
  v = v_d + v_lag;
}

}  // namespace tether
