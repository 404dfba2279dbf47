#pragma once
// Link metrics of one received stream: rate, one-way latency, round trip (from an echo), loss from
// sequence gaps, reorder and duplicate counts, interarrival jitter (RFC 3550).
//
// Clock assumption: one-way latency and jitter compare the sender's stamp with the receiver's
// clock. On one host every process reads the same CLOCK_MONOTONIC, and in lockstep every end reads
// the one SimClock, so the figure is exact. Across hosts it is only meaningful when both clocks
// share a time base (e.g. CLOCK_REALTIME disciplined by PTP); otherwise it is off by the clock
// offset, and the round trip (which compares stamps of one clock only) is the figure to trust:
// half of it is the one-way latency of a symmetric link.

#include <cstdint>
#include <string>

#include "common/clock.hpp"
#include "protocol/idl/tether.h"
#include "protocol/sequence_tracker.hpp"

namespace tether {

struct LinkStatsSnapshot {
  double rate_hz = 0.0;         // samples per second over the last complete window
  double latency_mean_s = 0.0;  // over the last complete window
  double latency_max_s = 0.0;   // over the last complete window
  double rtt_mean_s = 0.0;      // over the last complete window (0 without an echo)
  double jitter_s = 0.0;        // RFC 3550 running estimate
  std::uint64_t received = 0;   // every sample, duplicates included
  std::uint64_t lost = 0;       // sequence numbers never received (so far)
  std::uint64_t reordered = 0;  // arrived after a higher sequence number
  std::uint64_t duplicates = 0;
  std::uint64_t restarts = 0;  // sender restarted its sequence

  void toWire(tether_LinkStats& out) const;
  /// One line for the applications' console, e.g. "1000.0 Hz, latency 0.08/0.21 ms, ...".
  std::string format() const;
};

class LinkMetrics {
 public:
  explicit LinkMetrics(TimeNs window = kNsPerSecond) : window_(window) {}

  /// One received sample: its sequence number, the sender's stamp and the receiver's clock.
  void onSample(std::uint64_t seq, TimeNs stamp, TimeNs now);
  /// A round trip measured from an echo (e.g. WrenchFeedback.applied_target_stamp_ns).
  void onRoundTrip(TimeNs rtt);
  /// Closes the window when it is over; call at any rate (onSample calls it too).
  void update(TimeNs now);

  const LinkStatsSnapshot& snapshot() const { return snapshot_; }

 private:
  void closeWindow(TimeNs now);

  TimeNs window_;
  SequenceTracker sequence_;
  LinkStatsSnapshot snapshot_;
  // Loss bookkeeping since the last (re)start of the sender's sequence.
  std::uint64_t base_seq_ = 0;
  std::uint64_t unique_since_base_ = 0;
  std::uint64_t lost_before_restart_ = 0;
  // Jitter state.
  bool have_transit_ = false;
  TimeNs last_transit_ = 0;
  double jitter_ns_ = 0.0;
  // Current window.
  TimeNs window_start_ = -1;
  std::uint64_t window_count_ = 0;
  double window_latency_sum_ = 0.0;
  double window_latency_max_ = 0.0;
  double window_rtt_sum_ = 0.0;
  std::uint64_t window_rtt_count_ = 0;
};

}  // namespace tether
