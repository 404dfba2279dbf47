#pragma once
// The clutch: the operator is coupled to the robot only while engaged. Hold mode engages while
// the button is held; toggle mode flips on each press. Rising and falling edges are reported so
// the coupling re-anchors exactly once per engagement.

namespace tether {

enum class ClutchMode { kHold, kToggle };

class ClutchState {
 public:
  explicit ClutchState(ClutchMode mode = ClutchMode::kHold) : mode_(mode) {}

  /// Feeds the button; returns whether the clutch is engaged after it.
  bool update(bool button_pressed) {
    const bool was_engaged = engaged_;
    if (mode_ == ClutchMode::kHold) {
      engaged_ = button_pressed;
    } else if (button_pressed && !button_was_pressed_) {
      engaged_ = !engaged_;
    }
    button_was_pressed_ = button_pressed;
    just_engaged_ = engaged_ && !was_engaged;
    just_released_ = !engaged_ && was_engaged;
    return engaged_;
  }
  /// Forces the clutch out (safety, lost link); the operator must engage again.
  void release() {
    just_released_ = engaged_;
    just_engaged_ = false;
    engaged_ = false;
  }

  bool engaged() const { return engaged_; }
  bool justEngaged() const { return just_engaged_; }
  bool justReleased() const { return just_released_; }
  ClutchMode mode() const { return mode_; }

 private:
  ClutchMode mode_;
  bool engaged_ = false;
  bool button_was_pressed_ = false;
  bool just_engaged_ = false;
  bool just_released_ = false;
};

}  // namespace tether
