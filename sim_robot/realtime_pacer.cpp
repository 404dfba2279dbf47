#include "sim_robot/realtime_pacer.hpp"

#include <stdexcept>
#include <string>

namespace tether {

RealtimePacer::RealtimePacer(Clock& clock, TimeNs period, int max_catch_up)
    : clock_(clock), period_(period), max_catch_up_(max_catch_up) {
  if (period_ <= 0) throw std::invalid_argument("RealtimePacer: period must be > 0 ns");
  if (max_catch_up_ < 1) throw std::invalid_argument("RealtimePacer: max_catch_up must be >= 1");
}

void RealtimePacer::run(const std::function<bool()>& step) {
  TimeNs deadline = clock_.now();
  while (true) {
    clock_.sleepUntil(deadline);
    const TimeNs now = clock_.now();
    const TimeNs behind = (now - deadline) / period_;
    if (behind > max_catch_up_) {
      const TimeNs skipped = behind - max_catch_up_;
      stats_.dropped += static_cast<std::uint64_t>(skipped);
      deadline += skipped * period_;
    }
    // Run every step that is due by now.
    while (deadline <= clock_.now()) {
      if (clock_.now() - deadline > period_) ++stats_.late;
      ++stats_.steps;
      deadline += period_;
      if (!step()) return;
    }
  }
}

}  // namespace tether
