#pragma once
// A device whose handle follows a recorded trajectory exactly (no dynamics, no force output):
// for tests and for replaying a session's operator motion against a robot. A trajectory with
// quaternion columns gives the handle an orientation (slerp between samples).

#include "common/clock.hpp"
#include "operator_station/device/haptic_device.hpp"
#include "operator_station/human/intended_trajectory.hpp"

namespace tether {

class ReplayDevice final : public HapticDevice {
 public:
  ReplayDevice(const Clock& clock, SampledTrajectory trajectory, DeviceSpecs specs = {});

  void open() override;
  void close() override { open_ = false; }
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d& force_n) override { last_command_ = force_n; }
  void enableForces(bool) override {}
  DeviceSpecs specs() const override { return specs_; }
  DeviceStatus status() const override {
    return {false, open_ ? ForceOffCause::kSoftware : ForceOffCause::kDisconnected};
  }
  std::string name() const override { return "replay"; }

  const Eigen::Vector3d& lastCommandedForce() const { return last_command_; }
  bool finished() const;

 private:
  const Clock& clock_;
  SampledTrajectory trajectory_;
  DeviceSpecs specs_;
  bool open_ = false;
  TimeNs t0_ = 0;
  Eigen::Vector3d last_command_ = Eigen::Vector3d::Zero();
};

}  // namespace tether
