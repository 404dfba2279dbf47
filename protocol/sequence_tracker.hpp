#pragma once
// Classifies each received sequence number against the ones seen before: in order, after a gap,
// late (reordered), duplicate, or a sender restart. A 1024-wide bitmap below the highest number
// remembers which were seen, so nothing allocates.

#include <array>
#include <cstdint>

namespace tether {

class SequenceTracker {
 public:
  static constexpr std::uint64_t kWindow = 1024;

  enum class Kind : std::uint8_t {
    kFirst,      // the first sample (or the first after reset())
    kNext,       // highest + 1
    kGap,        // beyond highest + 1: gap() numbers are missing (so far)
    kLate,       // below highest, not seen before: reordered; fills one missing number
    kDuplicate,  // seen before
    kRestart,    // more than kWindow below highest: the sender restarted its count
  };

  struct Result {
    Kind kind;
    std::uint64_t gap;  // kGap: how many numbers were skipped
  };

  /// Classifies seq and records it.
  Result observe(std::uint64_t seq);
  void reset() { started_ = false; }

  std::uint64_t highest() const { return highest_; }
  bool started() const { return started_; }

 private:
  bool test(std::uint64_t seq) const;
  void set(std::uint64_t seq);
  void clearBits() { bits_.fill(0); }

  bool started_ = false;
  std::uint64_t highest_ = 0;
  std::array<std::uint64_t, kWindow / 64>
      bits_{};  // bit (seq % kWindow) for seq in (highest - kWindow, highest]
};

}  // namespace tether
