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

SequenceTracker::Result SequenceTracker::classify(std::uint64_t seq) const {
  if (!started_) return {Kind::kFirst, 0};
  if (seq > highest_) {
    const std::uint64_t gap = seq - highest_ - 1;
    if (gap >= kMaxJump) return {Kind::kRestart, 0, true};
    return {gap == 0 ? Kind::kNext : Kind::kGap, gap};
  }
  if (highest_ - seq >= kWindow) return {Kind::kRestart, 0, false};
  return {test(seq) ? Kind::kDuplicate : Kind::kLate, 0};
}

void SequenceTracker::advance(std::uint64_t seq) {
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
}

void SequenceTracker::record(std::uint64_t seq, const Result& result) {
  switch (result.kind) {
    case Kind::kRestart:
      has_before_ = true;
      before_highest_ = highest_;
      before_bits_ = bits_;
      [[fallthrough]];
    case Kind::kFirst:
      started_ = true;
      highest_ = seq;
      clearBits();
      set(seq);
      return;
    case Kind::kNext:
    case Kind::kGap:
      advance(seq);
      return;
    case Kind::kLate:
      set(seq);
      return;
    case Kind::kDuplicate:
      return;
  }
}

bool SequenceTracker::continuesBeforeRestart(std::uint64_t seq) const {
  return has_before_ && seq > before_highest_ && seq - before_highest_ - 1 < kMaxJump;
}

void SequenceTracker::resumeBeforeRestart(std::uint64_t seq) {
  highest_ = before_highest_;
  bits_ = before_bits_;
  has_before_ = false;
  advance(seq);
}

}  // namespace tether
