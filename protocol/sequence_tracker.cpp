#include "protocol/sequence_tracker.hpp"

namespace tether {

bool SequenceTracker::test(std::uint64_t seq) const {
  const std::uint64_t bit = seq % kWindow;
  return (bits_[bit / 64] >> (bit % 64)) & 1u;
}

void SequenceTracker::set(std::uint64_t seq) {
  const std::uint64_t bit = seq % kWindow;
  bits_[bit / 64] |= std::uint64_t{1} << (bit % 64);
}

SequenceTracker::Result SequenceTracker::observe(std::uint64_t seq) {
  if (!started_ || (seq < highest_ && highest_ - seq >= kWindow)) {
    const Kind kind = started_ ? Kind::kRestart : Kind::kFirst;
    started_ = true;
    highest_ = seq;
    clearBits();
    set(seq);
    return {kind, 0};
  }
  if (seq > highest_) {
    const std::uint64_t gap = seq - highest_ - 1;
    if (gap + 1 >= kWindow) {
      clearBits();
    } else {
      for (std::uint64_t s = highest_ + 1; s < seq; ++s) {  // forget what the window slides over
        const std::uint64_t bit = s % kWindow;
        bits_[bit / 64] &= ~(std::uint64_t{1} << (bit % 64));
      }
    }
    highest_ = seq;
    set(seq);
    return {gap == 0 ? Kind::kNext : Kind::kGap, gap};
  }
  if (test(seq)) return {Kind::kDuplicate, 0};
  set(seq);
  return {Kind::kLate, 0};
}

}  // namespace tether
