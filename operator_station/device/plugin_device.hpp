#pragma once
// A haptic device implemented by a shared library speaking the C ABI of
// operator_station/include/tether/haptic_device_plugin.h, loaded at run time.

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
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d& force_n) override;
  void enableForces(bool enable) override;
  DeviceSpecs specs() const override;
  DeviceStatus status() const override { return status_; }
  std::string name() const override;

 private:
  const Clock& clock_;
  std::string path_;
  void* library_ = nullptr;
  const tether_haptic_plugin_v1* api_ = nullptr;
  void* device_ = nullptr;
  bool open_ = false;
  TimeNs t0_ = 0;
  DeviceStatus status_{false, ForceOffCause::kDisconnected};
};

}  // namespace tether
