#include "common/rate_loop.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "common/log.hpp"

namespace tether {

DurationStats durationStats(const std::vector<TimeNs>& samples_ns) {
  DurationStats stats;
  if (samples_ns.empty()) return stats;
  std::vector<TimeNs> sorted = samples_ns;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double quantile) {
    const auto index =
        static_cast<std::size_t>(quantile * static_cast<double>(sorted.size() - 1) + 0.5);
    return nsToSeconds(sorted[std::min(index, sorted.size() - 1)]);
  };
  stats.count = sorted.size();
  stats.min_s = nsToSeconds(sorted.front());
  stats.median_s = at(0.5);
  stats.p99_s = at(0.99);
  stats.max_s = nsToSeconds(sorted.back());
  return stats;
}

RateLoop::RateLoop(Clock& clock, RateLoopOptions options, Callback callback)
    : clock_(clock), options_(std::move(options)), callback_(std::move(callback)) {
  if (options_.period <= 0) {
    throw std::invalid_argument("rate loop '" + options_.name + "': period must be > 0 ns (got " +
                                std::to_string(options_.period) + ")");
  }
  if (!callback_) throw std::invalid_argument("rate loop '" + options_.name + "': no callback");
  period_samples_.reserve(options_.max_period_samples);
  next_deadline_ = clock_.now();
}

bool RateLoop::poll() {
  const TimeNs now = clock_.now();
  if (now < next_deadline_) return false;
  tick(now);
  return true;
}

void RateLoop::tick(TimeNs now) {
  const TimeNs deadline = next_deadline_;
  if (last_tick_ >= 0 && options_.max_period_samples > 0) {
    const TimeNs measured = now - last_tick_;
    if (period_samples_.size() < options_.max_period_samples) {
      period_samples_.push_back(measured);
    } else {
      period_samples_[period_sample_next_] = measured;
      period_sample_next_ = (period_sample_next_ + 1) % options_.max_period_samples;
    }
  }
  last_tick_ = now;
  ++ticks_;
  // Deadlines strictly after this one that have already passed are missed: skip them on the grid.
  const TimeNs missed = (now - deadline) / options_.period;
  overruns_ += static_cast<std::uint64_t>(missed);
  next_deadline_ = deadline + (missed + 1) * options_.period;
  callback_(deadline);
}

void RateLoop::run() {
  if (options_.realtime_priority > 0) {
    realtime_ =
        requestRealtimeScheduling(options_.realtime_priority, "rate loop '" + options_.name + "'");
  }
  stop_requested_.store(false, std::memory_order_relaxed);
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    clock_.sleepUntil(next_deadline_);
    if (stop_requested_.load(std::memory_order_relaxed)) break;
    tick(clock_.now());
  }
}

DurationStats RateLoop::periodStats() const {
  return durationStats(period_samples_);
}

bool requestRealtimeScheduling(int priority, const std::string& who) {
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) return true;
  static std::once_flag said_once;
  std::call_once(said_once, [&] {
    spdlog::warn(
        "{}: SCHED_FIFO priority {} not permitted ({}); running with normal scheduling "
        "(grant CAP_SYS_NICE or an rtprio limit for real-time priority)",
        who, priority, std::strerror(rc));
  });
  return false;
}

}  // namespace tether
