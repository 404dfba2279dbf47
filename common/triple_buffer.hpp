#pragma once
// Lock-free latest-value exchange between one writer and one reader (triple buffering).
// The writer never waits, the reader never waits, nothing allocates after construction: the three
// slots are copies of a prototype, so values holding preallocated storage (Eigen matrices of fixed
// run-time size, reserved vectors) are reused in place.

#include <atomic>
#include <cstdint>

namespace tether {

template <typename T>
class TripleBuffer {
 public:
  explicit TripleBuffer(const T& prototype = T()) : slots_{prototype, prototype, prototype} {}

  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  // ---- writer side (one thread) ----

  /// The slot the writer fills; stays the writer's until publish().
  T& writeSlot() { return slots_[write_index_]; }

  /// Makes the write slot the latest value and hands the writer a free slot.
  void publish() {
    const std::uint8_t published = static_cast<std::uint8_t>(write_index_ | kFreshBit);
    const std::uint8_t previous = middle_.exchange(published, std::memory_order_acq_rel);
    write_index_ = previous & kIndexMask;
  }

  /// Copies value into the write slot and publishes it.
  void write(const T& value) {
    writeSlot() = value;
    publish();
  }

  // ---- reader side (one thread) ----

  /// Takes the newest published value if there is one since the last call; returns whether it did.
  bool update() {
    if ((middle_.load(std::memory_order_relaxed) & kFreshBit) == 0) return false;
    const std::uint8_t previous = middle_.exchange(read_index_, std::memory_order_acq_rel);
    read_index_ = previous & kIndexMask;
    ever_read_ = true;
    return true;
  }

  /// The reader's current value (the prototype until the first update() that returns true).
  const T& read() const { return slots_[read_index_]; }

  /// True once any value has been taken by the reader.
  bool hasValue() const {
    return ever_read_ || (middle_.load(std::memory_order_relaxed) & kFreshBit);
  }

  /// update() then read().
  const T& latest() {
    update();
    return read();
  }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFreshBit = 0x4;

  T slots_[3];
  std::uint8_t write_index_ = 0;                     // writer-owned
  alignas(64) std::atomic<std::uint8_t> middle_{1};  // shared: index of the middle slot + fresh bit
  alignas(64) std::uint8_t read_index_ = 2;          // reader-owned
  bool ever_read_ = false;                           // reader-owned
};

}  // namespace tether
