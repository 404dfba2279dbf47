#pragma once
// The one interface every haptic device backend implements (sim, replay, gamepad, plugin).
// Positions, velocities and forces are SI and in the device frame F_h.

#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace tether {

struct DeviceSpecs {
  double max_force_n = 0.0;            // continuous force the device can render
  double workspace_radius_m = 0.0;     // sphere around the workspace centre (F_h origin)
  double max_stiffness_n_per_m = 0.0;  // recommended maximum rendered stiffness
  double max_damping_ns_per_m = 0.0;   // recommended maximum rendered damping
  int button_count = 0;
  bool renders_force = true;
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
  /// Software enable/disable of the force output (cause kSoftware while disabled).
  virtual void enableForces(bool enable) = 0;
  virtual DeviceSpecs specs() const = 0;
  virtual DeviceStatus status() const = 0;
  virtual std::string name() const = 0;
};

}  // namespace tether
