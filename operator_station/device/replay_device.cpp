#include "operator_station/device/replay_device.hpp"

namespace tether {

ReplayDevice::ReplayDevice(const Clock& clock, SampledTrajectory trajectory, DeviceSpecs specs)
    : clock_(clock), trajectory_(std::move(trajectory)), specs_(specs) {
  specs_.renders_force = false;
  if (specs_.button_count == 0) specs_.button_count = 1;
}

void ReplayDevice::open() {
  open_ = true;
  t0_ = clock_.now();
}

DeviceReading ReplayDevice::read() {
  DeviceReading reading;
  if (!open_) return reading;
  const IntendedSample s =
      trajectory_.sample(trajectory_.points().front().t + nsToSeconds(clock_.now() - t0_));
  reading.position_m = s.position;
  reading.velocity_m_s = s.velocity;
  reading.buttons = s.clutch ? 1u : 0u;
  reading.has_orientation = s.has_orientation;
  reading.orientation = s.orientation;
  reading.angular_velocity_rad_s = s.angular_velocity;
  return reading;
}

bool ReplayDevice::finished() const {
  return open_ && nsToSeconds(clock_.now() - t0_) >= trajectory_.duration();
}

}  // namespace tether
