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
  /// and what failed (dlopen, missing entry point, ABI version, create).
  PluginDevice(const Clock& clock, const std::string& path, const std::string& options);
  ~PluginDevice() override;
  PluginDevice(const PluginDevice&) = delete;
  PluginDevice& operator=(const PluginDevice&) = delete;

  void open() override;
  void close() override;
  /// A reading that is not finite, or an orientation that is not a unit quaternion, is a fault:
  /// the device reads as disconnected (forces off), said once.
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d& force_n) override;
  void commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) override;
  void enableForces(bool enable) override;
  DeviceSpecs specs() const override;
  DeviceStatus status() const override { return status_; }
  std::string name() const override;
  /// The ABI version the library is used through (1 or 2).
  unsigned abiVersion() const { return v2_ != nullptr ? 2u : 1u; }

 private:
  void fault(const std::string& what);

  const Clock& clock_;
  std::string path_;
  void* library_ = nullptr;
  const tether_haptic_plugin_v1* v1_ = nullptr;  // exactly one of the two is set
  const tether_haptic_plugin_v2* v2_ = nullptr;
  void* device_ = nullptr;
  bool open_ = false;
  bool said_fault_ = false;
  TimeNs t0_ = 0;
  DeviceStatus status_{false, ForceOffCause::kDisconnected};
};

}  // namespace tether
