#include "operator_station/device/base_input.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace tether {

const char* BaseInputParameters::problem() const {
  if (!(max_speed_m_s > 0.0)) return "max_speed_m_s must be > 0";
  if (!(max_yaw_rate_rad_s > 0.0)) return "max_yaw_rate_rad_s must be > 0";
  if (!(deadzone >= 0.0 && deadzone < 1.0)) return "deadzone must be in [0, 1)";
  if (!(hold_s > 0.0)) return "hold_s must be > 0";
  return "";
}

namespace {

void check(const BaseInputParameters& p, const char* who) {
  if (const char* problem = p.problem(); problem[0] != '\0') {
    throw std::invalid_argument(std::string(who) + ": " + problem);
  }
}

}  // namespace

// ---- gamepad ----

GamepadBaseInput::GamepadBaseInput(std::string path, BaseInputParameters parameters)
    : path_(std::move(path)), parameters_(parameters) {
  check(parameters_, "base input gamepad");
}

GamepadBaseInput::~GamepadBaseInput() {
  close();
}

EvdevAxis* GamepadBaseInput::axis(int code) {
  switch (code) {
    case ABS_X:
      return &x_;
    case ABS_Y:
      return &y_;
    case ABS_RX:
      return &rx_;
    default:
      return nullptr;
  }
}

void GamepadBaseInput::setAxisRange(int code, int minimum, int maximum) {
  if (EvdevAxis* a = axis(code)) a->setRange(minimum, maximum);
}

void GamepadBaseInput::open() {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error("base input gamepad " + path_ +
                             ": cannot open: " + std::strerror(errno) +
                             " (is it an evdev device, and readable by this user?)");
  }
  for (int code : {ABS_X, ABS_Y, ABS_RX}) {
    input_absinfo info{};
    if (ioctl(fd_, EVIOCGABS(code), &info) == 0) setAxisRange(code, info.minimum, info.maximum);
  }
}

void GamepadBaseInput::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void GamepadBaseInput::applyEvent(const input_event& event) {
  if (event.type != EV_ABS) return;
  if (EvdevAxis* a = axis(event.code)) a->value = event.value;
}

BaseCommand GamepadBaseInput::command() const {
  const double dz = parameters_.deadzone;
  // Stick up is negative ABS_Y on most pads: up is forward (+x), left is +y, right stick left
  // turns left (+yaw).
  BaseCommand c;
  c.velocity_robot =
      parameters_.max_speed_m_s * Eigen::Vector2d(-y_.normalized(dz), -x_.normalized(dz));
  if (c.velocity_robot.norm() > parameters_.max_speed_m_s) {  // a diagonal: no faster than ahead
    c.velocity_robot *= parameters_.max_speed_m_s / c.velocity_robot.norm();
  }
  c.yaw_rate = -parameters_.max_yaw_rate_rad_s * rx_.normalized(dz);
  return c;
}

BaseCommand GamepadBaseInput::read(TimeNs) {
  if (fd_ < 0) return {};
  input_event events[64];
  for (;;) {
    const ssize_t n = ::read(fd_, events, sizeof events);
    if (n <= 0) {
      if (n < 0 && errno != EAGAIN && errno != EINTR) {
        spdlog::warn("base input {}: {} (unplugged?): the base command stops", name(),
                     std::strerror(errno));
        close();
        return {};
      }
      break;
    }
    for (ssize_t i = 0; i < n / static_cast<ssize_t>(sizeof(input_event)); ++i) {
      applyEvent(events[i]);
    }
  }
  return command();
}

// ---- keyboard ----

KeyboardBaseInput::KeyboardBaseInput(BaseInputParameters parameters, int fd)
    : parameters_(parameters), given_fd_(fd) {
  check(parameters_, "base input keyboard");
}

KeyboardBaseInput::~KeyboardBaseInput() {
  close();
}

void KeyboardBaseInput::open() {
  if (given_fd_ >= 0) {
    fd_ = given_fd_;
  } else {
    fd_ = ::open("/dev/tty", O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      throw std::runtime_error(std::string("base input keyboard: cannot open the terminal "
                                           "/dev/tty: ") +
                               std::strerror(errno) + " (run it from a terminal)");
    }
    owns_fd_ = true;
  }
  if (isatty(fd_) && tcgetattr(fd_, &saved_) == 0) {
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    restore_ = tcsetattr(fd_, TCSANOW, &raw) == 0;
  }
  const int flags = fcntl(fd_, F_GETFL);
  if (flags >= 0) fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
}

void KeyboardBaseInput::close() {
  if (fd_ < 0) return;
  if (restore_) tcsetattr(fd_, TCSANOW, &saved_);
  restore_ = false;
  if (owns_fd_) ::close(fd_);
  owns_fd_ = false;
  fd_ = -1;
}

void KeyboardBaseInput::applyKey(char key, TimeNs now) {
  const TimeNs until = now + secondsToNs(parameters_.hold_s);
  auto hold = [&](Held& h, double value) {
    h = {value, until};
  };
  switch (key) {
    case 'w':
      hold(forward_, 1.0);
      break;
    case 's':
      hold(forward_, -1.0);
      break;
    case 'a':
      hold(left_, 1.0);
      break;
    case 'd':
      hold(left_, -1.0);
      break;
    case 'q':
      hold(turn_, 1.0);
      break;
    case 'e':
      hold(turn_, -1.0);
      break;
    case ' ':
      forward_ = left_ = turn_ = Held{};
      break;
    default:
      break;
  }
}

BaseCommand KeyboardBaseInput::command(TimeNs now) const {
  auto value = [&](const Held& h) {
    return now < h.until ? h.value : 0.0;
  };
  BaseCommand c;
  c.velocity_robot = Eigen::Vector2d(value(forward_), value(left_));
  if (c.velocity_robot.norm() > 1.0) c.velocity_robot.normalize();
  c.velocity_robot *= parameters_.max_speed_m_s;
  c.yaw_rate = parameters_.max_yaw_rate_rad_s * value(turn_);
  return c;
}

BaseCommand KeyboardBaseInput::read(TimeNs now) {
  if (fd_ >= 0) {
    char keys[64];
    for (;;) {
      const ssize_t n = ::read(fd_, keys, sizeof keys);
      if (n <= 0) break;
      for (ssize_t i = 0; i < n; ++i) applyKey(keys[i], now);
    }
  }
  return command(now);
}

std::unique_ptr<BaseInput> makeBaseInput(const std::string& spec, BaseInputParameters parameters) {
  if (spec == "keyboard") return std::make_unique<KeyboardBaseInput>(parameters);
  if (spec == "gamepad") {
    return std::make_unique<GamepadBaseInput>("/dev/input/event0", parameters);
  }
  if (spec.rfind("gamepad:", 0) == 0 && spec.size() > 8) {
    return std::make_unique<GamepadBaseInput>(spec.substr(8), parameters);
  }
  throw std::invalid_argument("--base-input '" + spec +
                              "': use gamepad[:/dev/input/eventN] or keyboard");
}

}  // namespace tether
