#include "common/clock.hpp"

#include <cerrno>
#include <ctime>
#include <stdexcept>
#include <string>

namespace tether {

TimeNs SteadyClock::now() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

void SteadyClock::sleepUntil(TimeNs t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(t % kNsPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void SimClock::sleepUntil(TimeNs t) {
  std::unique_lock lock(mutex_);
  advanced_.wait(lock, [&] { return now() >= t; });
}

void SimClock::advance(TimeNs dt) {
  if (dt < 0)
    throw std::invalid_argument("SimClock::advance: dt must be >= 0 (got " + std::to_string(dt) +
                                ")");
  {
    std::lock_guard lock(mutex_);
    now_.fetch_add(dt, std::memory_order_acq_rel);
  }
  advanced_.notify_all();
}

void SimClock::set(TimeNs t) {
  {
    std::lock_guard lock(mutex_);
    const TimeNs current = now_.load(std::memory_order_acquire);
    if (t < current) {
      throw std::invalid_argument("SimClock::set: time may not go backwards (" + std::to_string(t) +
                                  " < " + std::to_string(current) + ")");
    }
    now_.store(t, std::memory_order_release);
  }
  advanced_.notify_all();
}

}  // namespace tether
