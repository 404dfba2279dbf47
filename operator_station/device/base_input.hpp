#pragma once
// A second input beside the haptic device that drives the robot's base (a BaseCommand in F_r):
//   gamepad[:PATH]  an evdev gamepad: left stick forward/back and left/right, right stick's
//                   horizontal axis the yaw rate (PATH: /dev/input/event0 by default);
//   keyboard        the terminal: w/s forward/back, a/d left/right, q/e turn left/right, space
//                   stops. A terminal reports no key release: a key holds its axis for hold_s
//                   after its last press or repeat (key repeat keeps a held key alive).
// Each gives at most max_speed_m_s and max_yaw_rate_rad_s.

#include <memory>
#include <string>

#include <linux/input.h>
#include <termios.h>

#include "common/clock.hpp"
#include "operator_station/device/evdev_axis.hpp"
#include "operator_station/teleop/base_command.hpp"

namespace tether {

struct BaseInputParameters {
  double max_speed_m_s = 0.3;
  double max_yaw_rate_rad_s = 0.6;
  double deadzone = 0.1;  // gamepad: a fraction of the stick's half range
  double hold_s = 0.6;    // keyboard: how long a press holds its axis (above the repeat delay)

  /// "" when valid, else what is wrong (naming the field).
  const char* problem() const;
};

class BaseInput {
 public:
  virtual ~BaseInput() = default;
  /// Throws std::runtime_error naming the input and why it cannot be opened.
  virtual void open() = 0;
  virtual void close() = 0;
  /// The command now (drains what arrived since the last read; never blocks).
  virtual BaseCommand read(TimeNs now) = 0;
  virtual std::string name() const = 0;
};

class GamepadBaseInput final : public BaseInput {
 public:
  GamepadBaseInput(std::string path, BaseInputParameters parameters);
  ~GamepadBaseInput() override;
  void open() override;
  void close() override;
  BaseCommand read(TimeNs now) override;
  std::string name() const override { return "gamepad " + path_; }

  /// What read() does with each event from the file, and open() with each axis range; public
  /// for tests.
  void applyEvent(const input_event& event);
  void setAxisRange(int code, int minimum, int maximum);
  BaseCommand command() const;

 private:
  EvdevAxis* axis(int code);
  std::string path_;
  BaseInputParameters parameters_;
  int fd_ = -1;
  EvdevAxis x_, y_, rx_;
};

class KeyboardBaseInput final : public BaseInput {
 public:
  /// fd -1: the controlling terminal (/dev/tty), put in non-canonical mode without echo while
  /// open; another fd (a pipe in tests) is read as it is.
  explicit KeyboardBaseInput(BaseInputParameters parameters, int fd = -1);
  ~KeyboardBaseInput() override;
  void open() override;
  void close() override;
  BaseCommand read(TimeNs now) override;
  std::string name() const override { return "keyboard"; }

  /// One key at time now (what read() does for each byte); public for tests.
  void applyKey(char key, TimeNs now);
  BaseCommand command(TimeNs now) const;

 private:
  struct Held {
    double value = 0.0;  // -1, 0 or +1
    TimeNs until = 0;
  };
  BaseInputParameters parameters_;
  int given_fd_;
  int fd_ = -1;
  bool owns_fd_ = false;
  bool restore_ = false;
  termios saved_{};
  Held forward_, left_, turn_;
};

/// "gamepad[:PATH]" or "keyboard"; throws std::invalid_argument naming the spec and the choices.
std::unique_ptr<BaseInput> makeBaseInput(const std::string& spec, BaseInputParameters parameters);

}  // namespace tether
