#pragma once
// A 3D Systems Touch / Touch X / Phantom (Omni, Desktop, Premium) through the OpenHaptics HD API,
// loaded at run time: libHD.so is dlopen'ed by its documented name (or the path given) and the C
// functions of HD/hd.h are resolved with dlsym, so no SDK is needed to build.
//
// The HD API wants forces from its servo thread: open() schedules an asynchronous callback
// (hdScheduleAsynchronous, HD_CALLBACK_CONTINUE) and starts the scheduler; each servo tick reads
// the device in an hdBeginFrame/hdEndFrame pair and renders the newest command. read() and
// commandForce() only exchange data with that callback, under a mutex.
//
// Units and frames: the HD frame is in millimetres with x to the operator's right, y up, z toward
// the operator, its origin fixed by the device's calibration; F_h is in metres with x forward
// (-z_HD), y left (-x_HD), z up (y_HD) and its origin at the centre of the usable workspace
// (HD_USABLE_WORKSPACE_DIMENSIONS). Forces are off at open (hdDisable(HD_FORCE_OUTPUT)), on while
// commands arrive (a servo-side watchdog drops them when the loop stops commanding), off at close
// and for good on any HD error but a query the device does not answer (status kDisconnected
// until opened again). A device with six output degrees of freedom (HD_OUTPUT_DOF, a 6-DOF
// Phantom) renders commandWrench's torque as HD_CURRENT_TORQUE (the Cartesian torque, mN m in the
// HD frame), saturated at its smallest nominal continuous gimbal torque; the others drop it. The
// device has no gravity compensation to enable (the Touch is balanced mechanically). Stylus button
// 1 is bit 0 of DeviceReading::buttons (the clutch, as in the other backends), button 2 bit 1.

#include <mutex>
#include <string>

#include "operator_station/device/haptic_device.hpp"

namespace tether {

/// The library the backend loads unless told otherwise (OpenHaptics' Linux library name).
inline constexpr const char* kHdDefaultLibrary = "libHD.so";

struct TouchOptions {
  std::string library = kHdDefaultLibrary;
  std::string device_name;   // the configuration name (Touch Setup); empty: HD_DEFAULT_DEVICE
  double watchdog_s = 0.05;  // forces off when not commanded for this long
};

class TouchDevice final : public HapticDevice {
 public:
  /// Loads the library and resolves the API; throws std::runtime_error naming the library.
  explicit TouchDevice(TouchOptions options);
  ~TouchDevice() override;
  TouchDevice(const TouchDevice&) = delete;
  TouchDevice& operator=(const TouchDevice&) = delete;

  /// Throws std::runtime_error naming the device, the library and the HD error.
  void open() override;
  void close() override;
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d& force_n) override;
  void commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) override;
  void enableForces(bool enable) override;
  DeviceSpecs specs() const override { return specs_; }
  DeviceStatus status() const override;
  std::string name() const override;

  /// Why forces went off for good (the HD error); empty without fault.
  std::string faultMessage() const;
  /// The usable workspace's centre in the HD frame (mm): F_h's origin.
  const Eigen::Vector3d& workspaceCentreMm() const { return centre_mm_; }

 private:
  struct Api;
  static unsigned int servoCallback(void* self);
  static unsigned int stopCallback(void* self);
  unsigned int servo();
  std::string who() const;
  void drainErrors();
  std::string errorText(unsigned int code) const;

  TouchOptions options_;
  void* library_ = nullptr;
  Api* api_ = nullptr;
  unsigned int handle_ = 0xFFFFFFFFu;  // HD_INVALID_HANDLE
  bool open_ = false;
  unsigned long servo_handle_ = 0;
  bool has_orientation_ = false;
  long watchdog_ticks_ = 50;           // servo ticks
  bool fault_logged_ = false;          // guarded by mutex_
  bool read_angular_velocity_ = true;  // the servo thread's, between open and close
  Eigen::Vector3d centre_mm_ = Eigen::Vector3d::Zero();
  DeviceSpecs specs_;

  mutable std::mutex mutex_;  // guards what follows, shared with the servo thread
  DeviceReading latest_;
  bool have_reading_ = false;
  Eigen::Vector3d command_hd_ = Eigen::Vector3d::Zero();  // newest command, HD frame (N)
  Eigen::Vector3d torque_hd_ = Eigen::Vector3d::Zero();   // its torque, HD frame (mN m)
  bool commanded_ = false;
  long ticks_since_command_ = 0;
  bool software_enabled_ = true;
  bool forces_on_ = false;
  bool faulted_ = false;
  std::string fault_;
};

}  // namespace tether
