#include "operator_station/device/sim_device.hpp"

#include <cmath>
#include <stdexcept>

namespace tether {

void integrateMassDamper(double mass, double damping, const Eigen::Vector3d& force, double dt,
                         Eigen::Vector3d& x, Eigen::Vector3d& v) {
  const double a = damping / mass;
  const double decay = std::exp(-a * dt);
  const Eigen::Vector3d v_terminal = force / damping;
  x += v_terminal * dt + (v - v_terminal) * (1.0 - decay) / a;
  v = v_terminal + (v - v_terminal) * decay;
}

SimDevice::SimDevice(Clock& clock, SimDeviceParameters parameters,
                     std::shared_ptr<HumanOperatorModel> human)
    : clock_(clock), parameters_(parameters), human_(std::move(human)) {
  if (!(parameters_.mass_kg > 0) || !(parameters_.damping_ns_per_m > 0) ||
      !(parameters_.step_s > 0)) {
    throw std::invalid_argument("sim device: mass, damping and step must be > 0");
  }
  if (!(parameters_.rotation_inertia_kg_m2 >= 0) ||
      !(parameters_.rotation_damping_nms_per_rad > 0)) {
    throw std::invalid_argument("sim device: rotation inertia >= 0 and its damping > 0");
  }
}

void SimDevice::open() {
  open_ = true;
  t0_ = clock_.now();
  sim_time_ = 0.0;
  last_command_time_ = -1.0;
}

void SimDevice::close() {
  open_ = false;
  commanded_force_.setZero();
  commanded_torque_.setZero();
}

ForceOffCause SimDevice::offCause(double t) const {
  if (!open_) return ForceOffCause::kDisconnected;
  if (!software_enabled_) return ForceOffCause::kSoftware;
  if (over_speed_) return ForceOffCause::kOverSpeed;
  if (last_command_time_ < 0 || t - last_command_time_ > parameters_.watchdog_s)
    return ForceOffCause::kWatchdog;
  return ForceOffCause::kNone;
}

void SimDevice::step(double t) {
  rendered_force_ =
      offCause(t) == ForceOffCause::kNone ? commanded_force_ : Eigen::Vector3d::Zero();
  human_force_ =
      human_ ? human_->force(t, position_, velocity_, rendered_force_) : Eigen::Vector3d::Zero();
  Eigen::Vector3d wall = Eigen::Vector3d::Zero();
  const double r = position_.norm();
  const double R = parameters_.specs.workspace_radius_m;
  if (r > R) {
    const Eigen::Vector3d n = position_ / r;
    wall = -parameters_.wall_stiffness_n_per_m * (r - R) * n -
           parameters_.wall_damping_ns_per_m * n.dot(velocity_) * n;
  }
  const double mass = parameters_.mass_kg + (human_ ? human_->handMass() : 0.0);
  const Eigen::Vector3d force = rendered_force_ + human_force_ + wall;
  integrateMassDamper(mass, parameters_.damping_ns_per_m, force, parameters_.step_s, position_,
                      velocity_);
  acceleration_ = (force - parameters_.damping_ns_per_m * velocity_) / mass;
  if (parameters_.rotation_inertia_kg_m2 > 0) {
    // The wrist: the same exact step about each axis (the handle's inertia isotropic), the
    // orientation turned by the step's rotation.
    rendered_torque_ =
        offCause(t) == ForceOffCause::kNone ? commanded_torque_ : Eigen::Vector3d::Zero();
    const Eigen::Vector3d hand =
        human_ ? human_->torque(t, orientation_, angular_velocity_) : Eigen::Vector3d::Zero();
    Eigen::Vector3d turned = Eigen::Vector3d::Zero();
    integrateMassDamper(parameters_.rotation_inertia_kg_m2,
                        parameters_.rotation_damping_nms_per_rad, rendered_torque_ + hand,
                        parameters_.step_s, turned, angular_velocity_);
    if (turned.norm() > 0) {
      orientation_ =
          (Eigen::Quaterniond(Eigen::AngleAxisd(turned.norm(), turned.normalized())) * orientation_)
              .normalized();
    }
  }
  // Over-speed latches until the handle is slow again (as the safety of real devices does).
  const double speed = velocity_.norm();
  if (speed > parameters_.max_speed_m_s) over_speed_ = true;
  if (over_speed_ && speed < 0.5 * parameters_.max_speed_m_s) over_speed_ = false;
}

DeviceReading SimDevice::read() {
  DeviceReading reading;
  if (!open_) return reading;
  const double now = nsToSeconds(clock_.now() - t0_);
  while (sim_time_ + parameters_.step_s <= now + 1e-12) {
    step(sim_time_);
    sim_time_ += parameters_.step_s;
  }
  reading.position_m = position_;
  reading.velocity_m_s = velocity_;
  reading.has_acceleration = true;
  reading.acceleration_m_s2 = acceleration_;
  if (parameters_.rotation_inertia_kg_m2 > 0) {
    reading.has_orientation = true;
    reading.orientation = orientation_;
    reading.angular_velocity_rad_s = angular_velocity_;
  }
  if (human_ && human_->clutchHeld(sim_time_)) reading.buttons |= 1u << parameters_.clutch_button;
  if (human_ && parameters_.wrist && parameters_.rotation_inertia_kg_m2 <= 0) {
    const IntendedSample intended = human_->intended(sim_time_);
    reading.has_orientation = intended.has_orientation;
    reading.orientation = intended.orientation;
    reading.angular_velocity_rad_s = intended.angular_velocity;
  }
  return reading;
}

void SimDevice::commandForce(const Eigen::Vector3d& force_n) {
  if (!open_) return;
  commanded_force_ = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
  commanded_torque_.setZero();  // a force alone: no torque until commandWrench says one
  const double max = parameters_.specs.max_force_n;
  if (commanded_force_.norm() > max) commanded_force_ *= max / commanded_force_.norm();
  last_command_time_ = nsToSeconds(clock_.now() - t0_);
}

void SimDevice::commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) {
  commandForce(force_n);
  if (!open_ || !parameters_.specs.renders_torque) return;
  commanded_torque_ = torque_nm.allFinite() ? torque_nm : Eigen::Vector3d::Zero();
  const double max = parameters_.specs.max_torque_nm;
  if (commanded_torque_.norm() > max) commanded_torque_ *= max / commanded_torque_.norm();
}

void SimDevice::enableForces(bool enable) {
  software_enabled_ = enable;
}

DeviceStatus SimDevice::status() const {
  const ForceOffCause cause = offCause(sim_time_);
  return {cause == ForceOffCause::kNone, cause};
}

}  // namespace tether
