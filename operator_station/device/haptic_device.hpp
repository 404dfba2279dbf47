#pragma once
// The one interface every haptic device backend implements (sim, replay, gamepad, plugin,
// forcedimension, touch). Positions, velocities, forces and torques are SI and in the device
// frame F_h (x forward, away from the operator; y left; z up; origin at the workspace centre).

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tether {

struct DeviceSpecs {
  double max_force_n = 0.0;            // continuous force the device can render
  double workspace_radius_m = 0.0;     // sphere around the workspace centre (F_h origin)
  double max_stiffness_n_per_m = 0.0;  // recommended maximum rendered stiffness
  double max_damping_ns_per_m = 0.0;   // recommended maximum rendered damping
  int button_count = 0;
  bool renders_force = true;
  bool renders_torque = false;  // commandWrench's torque reaches the handle
  double max_torque_nm = 0.0;   // continuous torque the device can render
};

/// Why forces are off; kNone while they are on.
enum class ForceOffCause { kNone, kButton, kWatchdog, kOverSpeed, kSoftware, kDisconnected };
const char* toString(ForceOffCause cause);

struct DeviceStatus {
  bool forces_enabled = false;
  ForceOffCause cause = ForceOffCause::kSoftware;
};

struct DeviceReading {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // F_h
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();  // F_h
  std::uint32_t buttons = 0;                               // bit i: button i pressed
  /// Whether the device measures the handle's orientation (a wrist or a gimbal); when false,
  /// orientation is the identity and angular_velocity zero.
  bool has_orientation = false;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();   // handle in F_h
  Eigen::Vector3d angular_velocity_rad_s = Eigen::Vector3d::Zero();  // F_h
  /// Whether the device knows the handle's acceleration (the simulated device, from its
  /// dynamics); when false the haptic loop estimates it from the velocity.
  bool has_acceleration = false;
  Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();  // F_h
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;
  /// Throws std::runtime_error naming the device and the cause when it cannot be opened.
  virtual void open() = 0;
  virtual void close() = 0;
  /// The current state; for simulated devices this also advances them to the clock's time.
  virtual DeviceReading read() = 0;
  /// The force to render until the next command (F_h, N). Non-finite forces are refused (zero).
  virtual void commandForce(const Eigen::Vector3d& force_n) = 0;
  /// Force and torque (F_h, N and N m). Devices that do not render torque drop it: the default
  /// forwards the force alone.
  virtual void commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) {
    (void)torque_nm;
    commandForce(force_n);
  }
  /// Software enable/disable of the force output (cause kSoftware while disabled).
  virtual void enableForces(bool enable) = 0;
  virtual DeviceSpecs specs() const = 0;
  virtual DeviceStatus status() const = 0;
  virtual std::string name() const = 0;
};

}  // namespace tether
