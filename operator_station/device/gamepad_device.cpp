#include "operator_station/device/gamepad_device.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace tether {

GamepadDevice::GamepadDevice(const Clock& clock, GamepadParameters parameters)
    : clock_(clock), parameters_(std::move(parameters)) {
  if (!(parameters_.max_speed_m_s > 0) ||
      !(parameters_.deadzone >= 0 && parameters_.deadzone < 1) ||
      !(parameters_.workspace_radius_m > 0)) {
    throw std::invalid_argument("gamepad: max speed > 0, deadzone in [0, 1), workspace radius > 0");
  }
}

GamepadDevice::~GamepadDevice() {
  close();
}

EvdevAxis* GamepadDevice::axis(int code) {
  switch (code) {
    case ABS_X:
      return &x_;
    case ABS_Y:
      return &y_;
    case ABS_RY:
      return &ry_;
    default:
      return nullptr;
  }
}

void GamepadDevice::setAxisRange(int code, int minimum, int maximum) {
  if (EvdevAxis* a = axis(code)) a->setRange(minimum, maximum);
}

void GamepadDevice::open() {
  fd_ = ::open(parameters_.path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error("gamepad " + parameters_.path +
                             ": cannot open: " + std::strerror(errno) +
                             " (is it an evdev device, and readable by this user?)");
  }
  for (int code : {ABS_X, ABS_Y, ABS_RY}) {
    input_absinfo info{};
    if (ioctl(fd_, EVIOCGABS(code), &info) == 0) setAxisRange(code, info.minimum, info.maximum);
  }
  last_read_ = clock_.now();
}

void GamepadDevice::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void GamepadDevice::applyEvent(const input_event& event) {
  if (event.type == EV_ABS) {
    if (EvdevAxis* a = axis(event.code)) a->value = event.value;
  } else if (event.type == EV_KEY) {
    const int bit = event.code == BTN_SOUTH ? 0 : event.code == BTN_EAST ? 1 : -1;
    if (bit >= 0) {
      if (event.value)
        buttons_ |= 1u << bit;
      else
        buttons_ &= ~(1u << bit);
    }
  }
}

void GamepadDevice::integrate(double dt_s) {
  const double dz = parameters_.deadzone;
  // Stick up is negative ABS_Y on most pads: up means forward (+x), left stick left means +y.
  velocity_ = parameters_.max_speed_m_s *
              Eigen::Vector3d(-y_.normalized(dz), -x_.normalized(dz), -ry_.normalized(dz));
  position_ += velocity_ * dt_s;
  const double r = position_.norm();
  if (r > parameters_.workspace_radius_m) {
    position_ *= parameters_.workspace_radius_m / r;
    velocity_ -= velocity_.dot(position_ / parameters_.workspace_radius_m) * position_ /
                 parameters_.workspace_radius_m;
  }
}

DeviceReading GamepadDevice::read() {
  DeviceReading reading;
  if (fd_ < 0) return reading;
  input_event events[64];
  for (;;) {
    const ssize_t n = ::read(fd_, events, sizeof events);
    if (n <= 0) {
      if (n < 0 && errno != EAGAIN && errno != EINTR) close();  // unplugged
      break;
    }
    for (ssize_t i = 0; i < n / static_cast<ssize_t>(sizeof(input_event)); ++i)
      applyEvent(events[i]);
  }
  const TimeNs now = clock_.now();
  integrate(nsToSeconds(now - last_read_));
  last_read_ = now;
  reading.position_m = position_;
  reading.velocity_m_s = velocity_;
  reading.buttons = buttons_;
  return reading;
}

DeviceSpecs GamepadDevice::specs() const {
  return {.max_force_n = 0.0,
          .workspace_radius_m = parameters_.workspace_radius_m,
          .max_stiffness_n_per_m = 0.0,
          .max_damping_ns_per_m = 0.0,
          .button_count = 2,
          .renders_force = false};
}

}  // namespace tether
