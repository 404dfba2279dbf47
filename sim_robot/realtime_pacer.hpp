#pragma once
// Paces physics steps to the wall clock: step k is due at start + k * period. After a late
// wake-up the pacer catches up (several steps back to back) so that simulated time stays locked
// to wall time; beyond max_catch_up steps behind it drops the missed deadlines instead.

#include <cstdint>
#include <functional>

#include "common/clock.hpp"

namespace tether {

struct PacerStats {
  std::uint64_t steps = 0;    // steps run
  std::uint64_t late = 0;     // steps that started more than one period after their deadline
  std::uint64_t dropped = 0;  // deadlines skipped because the pacer fell too far behind
};

class RealtimePacer {
 public:
  RealtimePacer(Clock& clock, TimeNs period, int max_catch_up);

  /// Calls step() at each deadline until step() returns false.
  void run(const std::function<bool()>& step);
  const PacerStats& stats() const { return stats_; }
  TimeNs period() const { return period_; }

 private:
  Clock& clock_;
  TimeNs period_;
  int max_catch_up_;
  PacerStats stats_;
};

}  // namespace tether
