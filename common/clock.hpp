#pragma once
// Time for everything in Tether: a steady wall clock for real-time runs and a manual clock that
// the caller advances for deterministic lockstep runs, behind one interface.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace tether {

/// Nanoseconds since an arbitrary epoch fixed per clock.
using TimeNs = std::int64_t;

constexpr TimeNs kNsPerSecond = 1'000'000'000;
constexpr double nsToSeconds(TimeNs t) {
  return static_cast<double>(t) * 1e-9;
}
constexpr TimeNs secondsToNs(double s) {
  return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}

class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimeNs now() const = 0;
  /// Returns once now() >= t. A wall clock sleeps; a simulated clock waits for someone to advance
  /// it.
  virtual void sleepUntil(TimeNs t) = 0;
  /// True for a clock that only moves when the program advances it.
  virtual bool isSimulated() const = 0;
};

/// CLOCK_MONOTONIC: never jumps, not affected by NTP steps.
class SteadyClock final : public Clock {
 public:
  TimeNs now() const override;
  void sleepUntil(TimeNs t) override;
  bool isSimulated() const override { return false; }
};

/// A clock that moves only when advanced: the single time base of a lockstep run.
class SimClock final : public Clock {
 public:
  explicit SimClock(TimeNs start = 0) : now_(start) {}
  TimeNs now() const override { return now_.load(std::memory_order_acquire); }
  void sleepUntil(TimeNs t) override;
  bool isSimulated() const override { return true; }

  /// Moves time forward by dt >= 0 and wakes every sleepUntil whose time has come.
  void advance(TimeNs dt);
  /// Sets time to t >= now().
  void set(TimeNs t);

 private:
  std::atomic<TimeNs> now_;
  std::mutex mutex_;
  std::condition_variable advanced_;
};

}  // namespace tether
