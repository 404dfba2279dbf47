#pragma once
// Logging with levels (spdlog underneath) and a throttle for messages from fast loops.

#include <cstdint>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "common/clock.hpp"

namespace tether {

/// Sets the global level from "trace", "debug", "info", "warn", "error", "critical" or "off";
/// throws std::invalid_argument naming the bad value otherwise.
void setLogLevel(std::string_view level);

/// The valid level names, for command-line help.
const char* logLevelNames();

/// Lets a message through at most once per interval and counts what it held back, so a 1 kHz loop
/// that keeps rejecting packets logs a line per second with the count, not a thousand.
class LogThrottle {
 public:
  explicit LogThrottle(TimeNs interval) : interval_(interval) {}

  /// True when the caller should log now; suppressed() then tells how many were held back since.
  bool allow(TimeNs now) {
    if (last_ >= 0 && now - last_ < interval_) {
      ++pending_;
      return false;
    }
    suppressed_ = pending_;
    pending_ = 0;
    last_ = now;
    return true;
  }
  std::uint64_t suppressed() const { return suppressed_; }

 private:
  TimeNs interval_;
  TimeNs last_ = -1;
  std::uint64_t pending_ = 0;
  std::uint64_t suppressed_ = 0;
};

}  // namespace tether
