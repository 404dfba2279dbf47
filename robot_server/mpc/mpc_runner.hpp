#pragma once
// Runs a RealTimeIterationMpc and publishes its policies through a lock-free latest-value buffer:
// - real-time mode: on its own thread, solving whenever a new observation has arrived;
// - lockstep mode: the caller triggers each solve, whose policy becomes visible only once the
//   clock has advanced by the emulated latency (publishDue(), called every tick).
// Records per call: solve time, iterations, cost, constraint violation, age of the replaced policy.

#include <atomic>
#include <condition_variable>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "common/clock.hpp"
#include "common/triple_buffer.hpp"
#include "robot_server/mpc/real_time_iteration.hpp"

namespace tether {

/// How the MPC keeps time (not what it computes: that is ControllerMode; nor what the server is
/// doing: ServerMode). kRealTime: its own thread solves whenever a new observation arrived, on the
/// wall clock; kLockstep: the caller triggers each solve, and its policy becomes visible after the
/// emulated latency on the caller's clock.
enum class ClockMode { kRealTime, kLockstep };

struct MpcObservation {
  double t = 0.0;  // s, on the runner's clock
  Vector x;
};

struct MpcCallRecord {
  double observation_time = 0.0;  // s
  double solve_time = 0.0;        // s of wall-clock compute
  int iterations = 0;
  double cost = 0.0;
  double merit = 0.0;
  double constraint_violation = 0.0;  // max over nodes of |g| (equalities), -h (inequalities)
  SolverStatus status = SolverStatus::kNotSolved;
  bool restarted = false;  // the warm-started solve failed and the call restarted (status: after)
  bool published = false;
  double publish_time = std::numeric_limits<double>::quiet_NaN();  // s, when it became visible
  /// Age of the policy it replaced at that moment: publish_time - replaced stamp (NaN: first).
  double replaced_policy_age = std::numeric_limits<double>::quiet_NaN();
};

class MpcRunner {
 public:
  MpcRunner(std::shared_ptr<const OptimalControlProblem> problem, MpcSettings settings,
            Matrix u_cold_start, Clock& clock, ClockMode mode);
  ~MpcRunner();
  MpcRunner(const MpcRunner&) = delete;
  MpcRunner& operator=(const MpcRunner&) = delete;

  ClockMode mode() const { return mode_; }

  /// Reader side for the whole-body controller (one reader thread).
  TripleBuffer<FeedbackPolicy>& policyBuffer() { return policies_; }

  // ---- real-time mode ----
  /// Newest observation (one writer thread); the MPC thread takes the latest.
  void setObservation(double t, ConstVectorRef x);
  void start();
  void stop();

  // ---- lockstep mode (all on the caller's thread) ----
  /// Solves at (t, x) now; the policy is published once clock.now() >= now + emulated latency.
  /// The emulated solver is busy for that long, whether the solve succeeded or not.
  void trigger(double t, ConstVectorRef x);
  /// Publishes the pending policy if its time has come; returns whether it did.
  bool publishDue();
  bool hasPending() const { return has_pending_; }
  /// Whether a trigger now starts a solve on a free solver: nothing in flight and the emulated
  /// latency of the last trigger passed (a failed solve took its time too).
  bool solverFree() const { return !has_pending_ && clock_.now() >= solver_free_at_; }

  /// Copy of the call records so far (the first MpcSettings::max_records calls).
  std::vector<MpcCallRecord> records() const;
  /// The newest call's record, kept however many calls there were (no allocation).
  MpcCallRecord lastRecord() const;
  /// Calls so far, and those whose result was not usable (no policy from them).
  std::uint64_t numCalls() const { return num_calls_.load(std::memory_order_acquire); }
  std::uint64_t numFailures() const { return num_failures_.load(std::memory_order_acquire); }
  std::uint64_t numPublished() const { return num_published_.load(std::memory_order_acquire); }
  /// Calls whose warm-started solve failed and that restarted, and those the restart recovered.
  std::uint64_t numRestarts() const { return num_restarts_.load(std::memory_order_acquire); }
  std::uint64_t numRecoveries() const { return num_recoveries_.load(std::memory_order_acquire); }
  const RealTimeIterationMpc& mpc() const { return mpc_; }

 private:
  void threadLoop();
  /// Solves and returns the record (its index in records_), or -1 when not recorded.
  std::ptrdiff_t solveAndRecord(double t, ConstVectorRef x);
  void publish(const FeedbackPolicy& policy, std::ptrdiff_t record);
  /// One line when calls start to fail or restart (why, and what was done), one when they end.
  void sayTrouble(bool restarted, const SolverResult& result);

  RealTimeIterationMpc mpc_;
  Clock& clock_;
  ClockMode mode_;
  TripleBuffer<FeedbackPolicy> policies_;
  TripleBuffer<MpcObservation> observations_;

  // Lockstep.
  FeedbackPolicy pending_;
  bool has_pending_ = false;
  TimeNs pending_due_ = 0;
  TimeNs solver_free_at_ = 0;  // the last trigger + the emulated latency
  std::ptrdiff_t pending_record_ = -1;

  // Publication bookkeeping (writer side).
  bool has_published_ = false;
  double published_stamp_ = 0.0;
  std::atomic<std::uint64_t> num_published_{0};

  mutable std::mutex records_mutex_;
  std::vector<MpcCallRecord> records_;
  MpcCallRecord last_record_;
  std::atomic<std::uint64_t> num_calls_{0};
  std::atomic<std::uint64_t> num_failures_{0};
  std::atomic<std::uint64_t> num_restarts_{0};
  std::atomic<std::uint64_t> num_recoveries_{0};
  std::uint64_t troubled_calls_ = 0;  // consecutive calls that failed or restarted (solver side)

  // Real-time thread.
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> observation_fresh_{false};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
};

}  // namespace tether
