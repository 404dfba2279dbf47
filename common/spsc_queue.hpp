#pragma once
// Bounded single-producer single-consumer queue. Slots are preallocated copies of a prototype and
// are filled in place (beginPush/commitPush), so pushing a row of a recorder or a sample of a
// stream allocates nothing. Neither side ever blocks: a full queue refuses, an empty one says so.

#include <atomic>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace tether {

template <typename T>
class SpscQueue {
 public:
  explicit SpscQueue(std::size_t capacity, const T& prototype = T())
      : slots_(capacity + 1, prototype) {
    if (capacity == 0) throw std::invalid_argument("SpscQueue: capacity must be > 0");
  }

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const { return slots_.size() - 1; }

  // ---- producer ----

  /// The next free slot to fill in place, or nullptr when the queue is full.
  T* beginPush() {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = increment(tail);
    if (next == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[tail];
  }
  /// Makes the slot returned by beginPush() visible to the consumer.
  void commitPush() {
    tail_.store(increment(tail_.load(std::memory_order_relaxed)), std::memory_order_release);
  }

  bool tryPush(const T& value) {
    T* slot = beginPush();
    if (slot == nullptr) return false;
    *slot = value;
    commitPush();
    return true;
  }

  // ---- consumer ----

  /// The oldest element, or nullptr when the queue is empty. Valid until pop().
  const T* front() const {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[head];
  }
  void pop() {
    head_.store(increment(head_.load(std::memory_order_relaxed)), std::memory_order_release);
  }

  bool tryPop(T& out) {
    const T* item = front();
    if (item == nullptr) return false;
    out = *item;
    pop();
    return true;
  }

  /// Approximate when the other side is active; exact when it is not.
  std::size_t size() const {
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    return tail >= head ? tail - head : tail + slots_.size() - head;
  }

 private:
  std::size_t increment(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }

  std::vector<T> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace tether
