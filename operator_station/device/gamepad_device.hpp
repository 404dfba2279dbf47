#pragma once
// A Linux input device (evdev gamepad) as a position input without force output: the left stick
// (x, y) and the right stick's vertical axis (z) give a velocity, integrated to a position inside
// the workspace sphere; the south button (A / cross) is the clutch (button 0), east is button 1.

#include <string>

#include <linux/input.h>

#include "common/clock.hpp"
#include "operator_station/device/evdev_axis.hpp"
#include "operator_station/device/haptic_device.hpp"

namespace tether {

struct GamepadParameters {
  std::string path = "/dev/input/event0";
  double max_speed_m_s = 0.1;
  double deadzone = 0.1;  // fraction of the stick's half range
  double workspace_radius_m = 0.075;
};

class GamepadDevice final : public HapticDevice {
 public:
  GamepadDevice(const Clock& clock, GamepadParameters parameters);
  ~GamepadDevice() override;

  void open() override;
  void close() override;
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d&) override {}
  void enableForces(bool) override {}
  DeviceSpecs specs() const override;
  DeviceStatus status() const override {
    return {false, fd_ >= 0 ? ForceOffCause::kSoftware : ForceOffCause::kDisconnected};
  }
  std::string name() const override { return "gamepad " + parameters_.path; }

  /// Applies one input event (what read() does for each event from the file); public for tests.
  void applyEvent(const input_event& event);
  /// Sets an axis range (what open() reads with EVIOCGABS); public for tests.
  void setAxisRange(int code, int minimum, int maximum);
  /// Integrates the stick velocity over dt_s (what read() does between reads); public for tests.
  void integrate(double dt_s);

 private:
  EvdevAxis* axis(int code);

  const Clock& clock_;
  GamepadParameters parameters_;
  int fd_ = -1;
  TimeNs last_read_ = 0;
  EvdevAxis x_, y_, ry_;
  std::uint32_t buttons_ = 0;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
};

}  // namespace tether
