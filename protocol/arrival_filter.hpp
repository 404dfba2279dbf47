#pragma once
// The arrival checks of a safety-relevant keep-last reader, run by Cyclone before a sample enters
// the reader's history (a SampleFilter): the joint count and the content checks of its Validator,
// which depend on the sample alone, then the writer binding. A sample refused here never
// displaces the newest valid one. Freshness and sequence stay with the Validator on the reading
// thread: they are judged against that thread's clock when the sample is acted on, and their state
// (the sequence window, a peer's clock estimate) belongs to that thread; the binding leaves only
// the bound writer's own samples for them to judge, and those arrive in order.

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "common/clock.hpp"
#include "common/log.hpp"
#include "protocol/dds.hpp"
#include "protocol/validation.hpp"

namespace tether {

/// What an ArrivalFilter refused, counted on Cyclone's threads (atomics), read from any thread.
class ArrivalRejects {
 public:
  void count(RejectReason reason) {
    counts_[static_cast<std::size_t>(reason)].fetch_add(1, std::memory_order_relaxed);
  }
  void countWrongJointCount() { wrong_joint_count_.fetch_add(1, std::memory_order_relaxed); }
  void countForeign() { foreign_.fetch_add(1, std::memory_order_relaxed); }

  /// The content verdicts by reason (a wrong joint count or another writer is no reason here).
  RejectCounts counts() const {
    RejectCounts c;
    for (std::size_t i = 0; i < kRejectReasonCount; ++i) {
      c.count[i] = counts_[i].load(std::memory_order_relaxed);
    }
    return c;
  }
  std::uint64_t wrongJointCount() const {
    return wrong_joint_count_.load(std::memory_order_relaxed);
  }
  /// Samples of writers other than the bound one.
  std::uint64_t foreign() const { return foreign_.load(std::memory_order_relaxed); }
  std::uint64_t total() const { return counts().total() + wrongJointCount() + foreign(); }

  /// From the reading thread: at most one warning per second saying what was refused since the
  /// previous one, as "<stream>: N samples refused on arrival ...".
  void report(const std::string& stream, TimeNs now) {
    const RejectCounts c = counts();
    const std::uint64_t total = c.total() + wrongJointCount() + foreign();
    if (total == reported_total_ || !throttle_.allow(now)) return;
    spdlog::warn(
        "{}: {} samples refused on arrival since the last message; in total: not_a_number {}, "
        "infinite {}, out_of_bounds {}, wrong joint count {}, other writers {}",
        stream, total - reported_total_, c[RejectReason::kNotANumber], c[RejectReason::kInfinite],
        c[RejectReason::kOutOfBounds], wrongJointCount(), foreign());
    reported_total_ = total;
  }

 private:
  std::array<std::atomic<std::uint64_t>, kRejectReasonCount> counts_{};
  std::atomic<std::uint64_t> wrong_joint_count_{0};
  std::atomic<std::uint64_t> foreign_{0};
  LogThrottle throttle_{kNsPerSecond};  // report()'s own
  std::uint64_t reported_total_ = 0;
};

/// Admits a sample when its joint count (types with num_joints, when given) and content pass and,
/// with a binding, its writer is the bound one (or binds). Thread-safe and allocation-free.
template <typename T, typename Limits>
class ArrivalFilter final : public SampleFilter<T> {
 public:
  /// num_joints 0: not checked. binding: nullptr for none; it outlives the filter.
  ArrivalFilter(const Limits& limits, std::uint32_t num_joints, WriterBinding* binding)
      : limits_(limits), num_joints_(num_joints), binding_(binding) {}

  bool admit(const T& m, const dds_sample_info_t& info) override {
    if constexpr (requires { m.num_joints; }) {
      if (num_joints_ != 0 && m.num_joints != num_joints_) {
        rejects_.countWrongJointCount();
        return false;
      }
    }
    if (const auto reason = checkContent(m, limits_)) {
      rejects_.count(*reason);
      return false;
    }
    if (binding_ != nullptr && !binding_->admit(info.publication_handle)) {
      rejects_.countForeign();
      return false;
    }
    return true;
  }
  void writerLost(dds_instance_handle_t publication) override {
    if (binding_ != nullptr) binding_->writerLost(publication);
  }

  ArrivalRejects& rejects() { return rejects_; }
  const ArrivalRejects& rejects() const { return rejects_; }

 private:
  const Limits limits_;
  const std::uint32_t num_joints_;
  WriterBinding* const binding_;
  ArrivalRejects rejects_;
};

}  // namespace tether
