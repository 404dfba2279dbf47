#pragma once
// A haptic device implemented by a shared library speaking the C ABI of
// operator_station/include/tether/haptic_device_plugin.h (version 2 when the library exports it,
// else version 1), loaded at run time.

#include <string>

#include "common/clock.hpp"
#include "operator_station/device/haptic_device.hpp"
#include "operator_station/include/tether/haptic_device_plugin.h"

namespace tether {

class PluginDevice final : public HapticDevice {
 public:
  /// Loads path and creates the device with options; throws std::runtime_error naming the file
  /// and what failed (dlopen, missing entry point, no table, ABI version, a NULL function, create).
  PluginDevice(const Clock& clock, const std::string& path, const std::string& options);
  ~PluginDevice() override;
  PluginDevice(const PluginDevice&) = delete;
  PluginDevice& operator=(const PluginDevice&) = delete;

  /// Also refuses the device's specs when a field is not finite or is negative, and clears a
  /// fault: opening the device again is the only way out of one.
  void open() override;
  void close() override;
  /// read() failing, a reading that is not finite, or an orientation that is not a unit quaternion
  /// is a fault, said once with the plugin's message: forces off (enable_forces(0), zero commanded
  /// from then on), status disconnected, and the device reads as its last good reading at rest
  /// with its buttons released (the clutch and the deadman let go, x_d stays where it was), until
  /// it is opened again.
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d& force_n) override;
  void commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) override;
  void enableForces(bool enable) override;
  /// What the device gave at open (before it, asked now; throws as open() does).
  DeviceSpecs specs() const override;
  DeviceStatus status() const override { return status_; }
  std::string name() const override;
  /// The ABI version the library is used through (1 or 2).
  unsigned abiVersion() const { return v2_ != nullptr ? 2u : 1u; }
  /// Whether a fault holds the forces off (until open()).
  bool faulted() const { return faulted_; }

 private:
  [[noreturn]] void refuseLoad(const std::string& what);
  void requireFunctions();
  DeviceSpecs askSpecs() const;
  void fault(const std::string& what);
  void sendWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm);

  const Clock& clock_;
  std::string path_;
  void* library_ = nullptr;
  const tether_haptic_plugin_v1* v1_ = nullptr;  // exactly one of the two is set
  const tether_haptic_plugin_v2* v2_ = nullptr;
  void* device_ = nullptr;
  bool open_ = false;
  bool faulted_ = false;
  DeviceReading last_good_;  // at a fault: at rest, buttons released
  DeviceSpecs specs_;        // checked at open
  TimeNs t0_ = 0;
  DeviceStatus status_{false, ForceOffCause::kDisconnected};
};

}  // namespace tether
