#pragma once
// A fixed-period loop on absolute deadlines: the k-th tick is due at start + k * period, so
// lateness never accumulates into drift. Counts overruns (deadlines that passed without a tick)
// and records the measured period between ticks. Works with either clock: run() sleeps on the
// clock (wall clock, or a SimClock advanced by another thread); poll() is for lockstep, where the
// caller advances the SimClock and asks the loop to fire what is due.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/clock.hpp"

namespace tether {

/// Order statistics of a set of durations, in seconds.
struct DurationStats {
  std::size_t count = 0;
  double min_s = 0.0;
  double median_s = 0.0;
  double p99_s = 0.0;
  double max_s = 0.0;
};

/// Computes DurationStats over samples (ns); sorts a copy, so keep it out of hot loops.
DurationStats durationStats(const std::vector<TimeNs>& samples_ns);

struct RateLoopOptions {
  std::string name = "loop";
  TimeNs period = 1'000'000;  // 1 kHz
  /// SCHED_FIFO priority for run() (1..99); 0 keeps the thread's normal scheduling.
  int realtime_priority = 0;
  /// How many period samples to keep (a ring; the newest win).
  std::size_t max_period_samples = 100'000;
};

class RateLoop {
 public:
  using Callback = std::function<void(TimeNs deadline)>;

  RateLoop(Clock& clock, RateLoopOptions options, Callback callback);

  /// Lockstep: runs the callback once if a deadline is due at clock.now(); deadlines that passed
  /// beyond the first are overruns and are skipped (the loop never fires twice to catch up).
  /// Returns whether it ran the callback.
  bool poll();

  /// Real-time: sleeps on the clock to each deadline and ticks, until stop() is called.
  /// Asks for SCHED_FIFO first when options.realtime_priority > 0 (says once if it may not). With
  /// SCHED_FIFO it sleeps every period: a tick that overran its next deadline skips to the one
  /// after (counted as overruns) rather than ticking back to back and starving the machine.
  void run();
  void stop() { stop_requested_.store(true, std::memory_order_relaxed); }

  std::uint64_t ticks() const { return ticks_; }
  std::uint64_t overruns() const { return overruns_; }
  TimeNs nextDeadline() const { return next_deadline_; }
  TimeNs period() const { return options_.period; }
  /// Measured time between consecutive ticks (the first tick has no predecessor).
  DurationStats periodStats() const;
  /// Whether run() got SCHED_FIFO.
  bool realtimeScheduling() const { return realtime_; }

 private:
  void tick(TimeNs now);

  Clock& clock_;
  RateLoopOptions options_;
  Callback callback_;
  TimeNs next_deadline_;
  TimeNs last_tick_ = -1;
  std::uint64_t ticks_ = 0;
  std::uint64_t overruns_ = 0;
  std::vector<TimeNs> period_samples_;
  std::size_t period_sample_next_ = 0;
  std::atomic<bool> stop_requested_{false};
  bool realtime_ = false;
};

/// Where SCHED_FIFO is not permitted, a real-time loop's thread gets this nice value instead (when
/// the process may lower nice values), so it still preempts the normal-priority MPC workers.
inline constexpr int kRealtimeFallbackNice = -10;

/// Tries to give the calling thread SCHED_FIFO at the priority; when the process may not, sets the
/// thread's nice value to fallback_nice instead (if allowed) and logs one line per process naming
/// who asked, why it failed and what it got. Returns whether SCHED_FIFO was granted.
bool requestRealtimeScheduling(int priority, const std::string& who,
                               int fallback_nice = kRealtimeFallbackNice);

/// Puts the calling thread on normal scheduling (SCHED_OTHER, in case it inherited SCHED_FIFO),
/// at least as nice as `nice`: for work the real-time loops must preempt (the MPC's).
void requestNormalScheduling(int nice);

/// Whether the calling thread asked for real-time scheduling (requestRealtimeScheduling, granted
/// or not, and no requestNormalScheduling since): what it calls must not wait for a lock that a
/// normal-priority thread may hold while it writes a log line (an inversion that stalls the loop
/// for as long as that thread is kept off the cores).
bool onRealtimeThread();

/// Keeps a SCHED_FIFO loop that runs behind (steps back to back to catch up) from starving the
/// machine: after `limit` late steps in a row it sleeps one `pause` on the clock.
class CatchUpBrake {
 public:
  CatchUpBrake(Clock& clock, int limit, TimeNs pause)
      : clock_(clock), limit_(limit), pause_(pause) {}
  /// After each step: late, when it started more than a period after its deadline. Returns true
  /// when it paused.
  bool afterStep(bool late);
  std::uint64_t pauses() const { return pauses_; }

 private:
  Clock& clock_;
  int limit_;
  TimeNs pause_;
  int streak_ = 0;
  std::uint64_t pauses_ = 0;
};

}  // namespace tether
