#pragma once
// Small helpers of the DDS tests: bounded waits for discovery.

#include <functional>

#include "common/clock.hpp"

namespace tether::test {

/// Polls `done` every 10 ms for at most timeout_s; returns its last value.
inline bool waitFor(const std::function<bool()>& done, double timeout_s) {
  SteadyClock clock;
  const TimeNs end = clock.now() + secondsToNs(timeout_s);
  while (!done()) {
    if (clock.now() >= end) return false;
    clock.sleepUntil(clock.now() + 10'000'000);
  }
  return true;
}

}  // namespace tether::test
