#include "common/rate_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>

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
    const TimeNs now = clock_.now();
    if (realtime_ && now >= next_deadline_) {
      const TimeNs missed = (now - next_deadline_) / options_.period + 1;
      overruns_ += static_cast<std::uint64_t>(missed);
      next_deadline_ += missed * options_.period;
    }
  }
}

DurationStats RateLoop::periodStats() const {
  return durationStats(period_samples_);
}

namespace {

thread_local bool realtime_thread = false;  // see onRealtimeThread()

/// The calling thread's nice value (Linux: per thread); 0 when set, else the errno.
int setThreadNice(int nice) {
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  return ::setpriority(PRIO_PROCESS, tid, nice) == 0 ? 0 : errno;
}

}  // namespace

bool requestRealtimeScheduling(int priority, const std::string& who, int fallback_nice) {
  realtime_thread = true;
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) return true;
  const int nice_rc = setThreadNice(fallback_nice);
  static std::once_flag said_once;
  std::call_once(said_once, [&] {
    spdlog::warn(
        "{}: SCHED_FIFO priority {} not permitted ({}); {} (grant CAP_SYS_NICE or an rtprio "
        "limit for real-time priority)",
        who, priority, std::strerror(rc),
        nice_rc == 0 ? "nice " + std::to_string(fallback_nice) + " instead"
                     : "normal scheduling (nice " + std::to_string(fallback_nice) +
                           " not permitted either: " + std::strerror(nice_rc) + ")");
  });
  return false;
}

bool onRealtimeThread() {
  return realtime_thread;
}

void requestNormalScheduling(int nice) {
  realtime_thread = false;
  int policy = SCHED_OTHER;
  sched_param param{};
  if (pthread_getschedparam(pthread_self(), &policy, &param) == 0 && policy != SCHED_OTHER) {
    param.sched_priority = 0;
    pthread_setschedparam(pthread_self(), SCHED_OTHER, &param);
  }
  // Only ever lower the priority: a process started under `nice` keeps its niceness.
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int current = ::getpriority(PRIO_PROCESS, tid);
  if (errno == 0 && current < nice) setThreadNice(nice);
}

bool CatchUpBrake::afterStep(bool late) {
  streak_ = late ? streak_ + 1 : 0;
  if (streak_ < limit_) return false;
  streak_ = 0;
  ++pauses_;
  clock_.sleepUntil(clock_.now() + pause_);
  return true;
}

}  // namespace tether
