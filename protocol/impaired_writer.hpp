#pragma once
// Impairment stages wired to DDS. ImpairedWriter: a writer with a stage in front of it; in lockstep
// the sending loop calls pump() on every tick of the simulated clock (deterministic), in real time
// startThread() delivers each sample when it is due. ImpairedInbox: a stage after a reader, for
// the end that emulates both directions (the operator's --impair-down applies to what it receives).
// Without impairments both pass samples straight through.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "protocol/impairment_stage.hpp"

namespace tether {

/// Counters of one stage, copied out under its lock.
struct ImpairmentStats {
  std::uint64_t submitted = 0;
  std::uint64_t lost = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t delivered = 0;
  std::uint64_t overflow = 0;
  std::size_t pending = 0;
};

template <typename T>
ImpairmentStats statsOf(const ImpairmentStage<T>& stage) {
  ImpairmentStats s;
  s.submitted = stage.model().submitted();
  s.lost = stage.model().lost();
  s.duplicated = stage.model().duplicated();
  s.delivered = stage.delivered();
  s.overflow = stage.overflowDrops();
  s.pending = stage.pending();
  return s;
}

template <typename T>
class ImpairedWriter {
 public:
  ImpairedWriter(Writer<T>& writer, const ImpairmentConfig& config, Clock& clock,
                 std::size_t capacity = 4096)
      : writer_(writer), clock_(clock), active_(config.active()), stage_(config, capacity) {}
  ~ImpairedWriter() { stopThread(); }
  ImpairedWriter(const ImpairedWriter&) = delete;
  ImpairedWriter& operator=(const ImpairedWriter&) = delete;

  /// Sends (now, or later, or never, as the impairments decide).
  void write(const T& sample) {
    if (!active_) {
      writer_.write(sample);
      return;
    }
    std::lock_guard lock(mutex_);
    const std::optional<TimeNs> before = stage_.nextDue();
    stage_.submit(sample, clock_.now());
    releaseLocked();
    const std::optional<TimeNs> after = stage_.nextDue();
    if (after && (!before || *after < *before)) wake_.notify_one();
  }

  /// Delivers whatever is due by the clock's now().
  void pump() {
    if (!active_) return;
    std::lock_guard lock(mutex_);
    releaseLocked();
  }

  /// Real time only: a thread that delivers each sample at its due time.
  void startThread() {
    if (!active_ || thread_.joinable()) return;
    if (clock_.isSimulated())
      throw std::logic_error(
          "ImpairedWriter::startThread: a simulated clock is pumped, not threaded");
    stop_ = false;
    thread_ = std::thread([this] { run(); });
  }
  void stopThread() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }

  bool active() const { return active_; }
  ImpairmentStats stats() {
    std::lock_guard lock(mutex_);
    return statsOf(stage_);
  }

 private:
  void releaseLocked() {
    stage_.release(clock_.now(), [this](const T& s) { writer_.write(s); });
  }

  void run() {
    std::unique_lock lock(mutex_);
    while (!stop_) {
      releaseLocked();
      const std::optional<TimeNs> due = stage_.nextDue();
      if (due) {
        wake_.wait_for(lock, std::chrono::nanoseconds(std::max<TimeNs>(*due - clock_.now(), 0)));
      } else {
        wake_.wait_for(lock, std::chrono::milliseconds(100));
      }
    }
  }

  Writer<T>& writer_;
  Clock& clock_;
  bool active_;
  std::mutex mutex_;
  std::condition_variable wake_;
  ImpairmentStage<T> stage_;
  std::thread thread_;
  bool stop_ = false;
};

/// Received samples held back as the impairments say. The reception side calls submit() (any
/// thread), the consumer calls release() on its own tick; both take a short lock.
template <typename T>
class ImpairedInbox {
 public:
  ImpairedInbox(const ImpairmentConfig& config, Clock& clock, std::size_t capacity = 4096)
      : clock_(clock), stage_(config, capacity) {}

  void submit(const T& sample) {
    std::lock_guard lock(mutex_);
    stage_.submit(sample, clock_.now());
  }
  /// Calls deliver(sample) for each sample due by now, in arrival order; returns how many.
  template <typename F>
  std::size_t release(F&& deliver) {
    std::lock_guard lock(mutex_);
    return stage_.release(clock_.now(), deliver);
  }
  ImpairmentStats stats() {
    std::lock_guard lock(mutex_);
    return statsOf(stage_);
  }

 private:
  Clock& clock_;
  std::mutex mutex_;
  ImpairmentStage<T> stage_;
};

}  // namespace tether
