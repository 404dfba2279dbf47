#pragma once
// Classifies each received sequence number against the ones seen before: in order, after a gap,
// late (reordered), duplicate, or a sender restart. A 1024-wide bitmap below the highest number
// remembers which were seen, so nothing allocates. The numbering from before the last restart is
// kept (highest and bitmap), so a gate can go back to it when the "restart" was an intruder's.

#include <array>
#include <cstdint>

namespace tether {

class SequenceTracker {
 public:
  static constexpr std::uint64_t kWindow = 1024;
  /// A jump forward by more than this is no gap but a restart (a sender numbering from elsewhere,
  /// or a forged number): 2^20 samples is 17 minutes of a 1 kHz stream, far beyond any loss a
  /// live link survives, and far below the 2^62..2^64 a forger picks to stay ahead.
  static constexpr std::uint64_t kMaxJump = std::uint64_t{1} << 20;

  enum class Kind : std::uint8_t {
    kFirst,      // the first sample (or the first after reset())
    kNext,       // highest + 1
    kGap,        // beyond highest + 1 by at most kMaxJump: gap() numbers are missing (so far)
    kLate,       // below highest, not seen before: reordered; fills one missing number
    kDuplicate,  // seen before
    kRestart,    // more than kWindow below highest, or more than kMaxJump above it (forward)
  };

  struct Result {
    Kind kind;
    std::uint64_t gap;     // kGap: how many numbers were skipped
    bool forward = false;  // kRestart: above highest (a jump), not below it
  };

  /// Classifies seq without recording it.
  Result classify(std::uint64_t seq) const;
  /// Records seq as classify() said (a duplicate changes nothing). A restart keeps the numbering
  /// it leaves as the one before the restart.
  void record(std::uint64_t seq, const Result& result);
  /// Classifies seq and records it.
  Result observe(std::uint64_t seq) {
    const Result r = classify(seq);
    record(seq, r);
    return r;
  }
  void reset() {
    started_ = false;
    has_before_ = false;
  }

  /// seq continues the numbering from before the last restart: above its highest by at most
  /// kMaxJump (false when there is none).
  bool continuesBeforeRestart(std::uint64_t seq) const;
  /// Returns to the numbering from before the last restart and records seq in it (after
  /// continuesBeforeRestart(seq)); the restarted numbering is forgotten.
  void resumeBeforeRestart(std::uint64_t seq);
  void forgetBeforeRestart() { has_before_ = false; }

  std::uint64_t highest() const { return highest_; }
  bool started() const { return started_; }

 private:
  using Bits = std::array<std::uint64_t, kWindow / 64>;
  bool test(std::uint64_t seq) const;
  void set(std::uint64_t seq);
  void advance(std::uint64_t seq);  // seq > highest_, recorded as the new highest
  void clearBits() { bits_.fill(0); }

  bool started_ = false;
  std::uint64_t highest_ = 0;
  Bits bits_{};              // bit (seq % kWindow) for seq in (highest - kWindow, highest]
  bool has_before_ = false;  // the numbering before the last restart:
  std::uint64_t before_highest_ = 0;
  Bits before_bits_{};
};

}  // namespace tether
