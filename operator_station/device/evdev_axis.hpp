#pragma once
// One absolute axis of a Linux input device (evdev): its range (EVIOCGABS) and latest value,
// normalised to [-1, 1] around the centre with a deadzone.

#include <algorithm>
#include <cmath>

namespace tether {

struct EvdevAxis {
  int minimum = -32768, maximum = 32767, value = 0;

  void setRange(int min, int max) {
    minimum = min;
    maximum = max;
    value = (min + max) / 2;
  }
  /// In [-1, 1]; 0 within `deadzone` (a fraction of the half range) of the centre, and continuous
  /// past it.
  double normalized(double deadzone) const {
    const double centre = 0.5 * (minimum + maximum);
    const double half = 0.5 * (maximum - minimum);
    if (half <= 0) return 0.0;
    const double u = std::clamp((value - centre) / half, -1.0, 1.0);
    if (std::abs(u) <= deadzone) return 0.0;
    return std::copysign((std::abs(u) - deadzone) / (1.0 - deadzone), u);
  }
};

}  // namespace tether
