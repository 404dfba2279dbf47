#include "robot_server/mpc/mpc_runner.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "common/log.hpp"
#include "common/rate_loop.hpp"

namespace tether {
namespace {

/// The MPC thread's nice value, where the process may lower it: above background work (a build,
/// logging, another user's jobs), which would otherwise take its share of a small machine's
/// cores, and below the real-time loops (SCHED_FIFO, or their nice kLoopsNice where that is
/// refused).
constexpr int kMpcNice = -5;
constexpr int kLoopsNice = -10;  // the real-time loops' fallback (requestRealtimeScheduling)

/// Puts the calling (MPC) thread at kMpcNice when it runs at the default 0, and says once what it
/// got; a process started under `nice` keeps its niceness. Only where the loops' kLoopsNice is
/// permitted too (the thread goes there first, then back up to kMpcNice, which is always
/// permitted): a limit that allows -5 but not -10 would put the MPC above the WBC.
void raiseMpcPriority() {
  static std::atomic<bool> said{false};
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int current = ::getpriority(PRIO_PROCESS, tid);
  if (errno != 0 || current != 0) return;
  if (::setpriority(PRIO_PROCESS, tid, kLoopsNice) == 0 &&
      ::setpriority(PRIO_PROCESS, tid, kMpcNice) == 0) {
    if (!said.exchange(true)) {
      spdlog::info(
          "mpc: the MPC thread runs at nice {} (above background work, below the "
          "real-time loops)",
          kMpcNice);
    }
  } else {
    const int error = errno;
    ::setpriority(PRIO_PROCESS, tid, 0);  // as it was (raising the value is always permitted)
    if (!said.exchange(true)) {
      spdlog::info(
          "mpc: the MPC thread stays at nice 0 (nice {} for the real-time loops not permitted: "
          "{}): background work shares its cores",
          kLoopsNice, std::strerror(error));
    }
  }
}

MpcObservation observationPrototype(int nx) {
  MpcObservation observation;
  observation.x = Vector::Zero(nx);
  return observation;
}

}  // namespace

MpcRunner::MpcRunner(std::shared_ptr<const OptimalControlProblem> problem, MpcSettings settings,
                     Matrix u_cold_start, Clock& clock, ClockMode mode)
    : mpc_(std::move(problem), std::move(settings), std::move(u_cold_start)),
      clock_(clock),
      mode_(mode),
      policies_(mpc_.plan()),
      observations_(observationPrototype(mpc_.solver().problem().stateDim())),
      pending_(mpc_.plan()) {
  records_.reserve(std::min<std::size_t>(mpc_.settings().max_records, 4096));
}

MpcRunner::~MpcRunner() {
  stop();
}

void MpcRunner::setObservation(double t, ConstVectorRef x) {
  MpcObservation& slot = observations_.writeSlot();
  slot.t = t;
  slot.x = x;
  observations_.publish();
  observation_fresh_.store(true, std::memory_order_release);
  wake_.notify_one();
}

void MpcRunner::start() {
  if (mode_ != ClockMode::kRealTime) {
    throw std::logic_error("mpc: start() is for real-time mode; in lockstep mode call trigger()");
  }
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { threadLoop(); });
}

void MpcRunner::stop() {
  if (!running_.exchange(false)) return;
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void MpcRunner::threadLoop() {
  // Below the real-time loops (the WBC, a simulator's physics), whoever started this thread,
  // and above background work.
  requestNormalScheduling(0);
  raiseMpcPriority();
  while (running_.load(std::memory_order_acquire)) {
    if (!observations_.update()) {
      std::unique_lock<std::mutex> lock(wake_mutex_);
      // A missed notification costs at most the timeout.
      wake_.wait_for(lock, std::chrono::milliseconds(1), [this] {
        return observation_fresh_.load(std::memory_order_acquire) ||
               !running_.load(std::memory_order_acquire);
      });
      observation_fresh_.store(false, std::memory_order_release);
      continue;
    }
    const MpcObservation& observation = observations_.read();
    const std::ptrdiff_t record = solveAndRecord(observation.t, observation.x);
    if (mpc_.solver().result().policy_valid) publish(mpc_.plan(), record);
  }
}

void MpcRunner::sayTrouble(bool restarted, const SolverResult& result) {
  if (!restarted && result.policy_valid) {
    if (troubled_calls_ > 0) {
      spdlog::info("mpc: solving from the warm start again after {} calls that failed or restarted",
                   troubled_calls_);
    }
    troubled_calls_ = 0;
    return;
  }
  if (troubled_calls_++ > 0) return;
  if (restarted) {
    spdlog::warn(
        "mpc: the warm-started solve failed ({}); restarted from the measured state and the "
        "nominal inputs at regularization {:g}: {}",
        mpc_.restartReason(), mpc_.settings().restart_regularization,
        result.policy_valid ? "recovered"
                            : "failed too (" + result.message +
                                  "): the next call starts cold, the last policy and then the "
                                  "posture hold stay in charge");
  } else {
    spdlog::warn(
        "mpc: a cold-started solve failed ({}): the next call starts cold again, the last policy "
        "and then the posture hold stay in charge",
        result.message.empty() ? solverStatusName(result.status) : result.message);
  }
}

std::ptrdiff_t MpcRunner::solveAndRecord(double t, ConstVectorRef x) {
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t restarts_before = mpc_.restarts();
  const SolverResult& result = mpc_.update(t, x);
  const bool restarted = mpc_.restarts() != restarts_before;
  if (restarted) num_restarts_.fetch_add(1, std::memory_order_acq_rel);
  if (restarted && result.policy_valid) num_recoveries_.fetch_add(1, std::memory_order_acq_rel);
  sayTrouble(restarted, result);
  const double solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MpcCallRecord record;
  record.observation_time = t;
  record.solve_time = solve_time;
  record.iterations = result.iterations;
  record.cost = result.cost;
  record.merit = result.merit;
  record.constraint_violation =
      std::max(result.max_equality_violation, result.max_inequality_violation);
  record.status = result.status;
  record.restarted = restarted;
  num_calls_.fetch_add(1, std::memory_order_acq_rel);
  if (!result.policy_valid) num_failures_.fetch_add(1, std::memory_order_acq_rel);
  std::lock_guard<std::mutex> lock(records_mutex_);
  last_record_ = record;
  if (records_.size() >= mpc_.settings().max_records) return -1;
  records_.push_back(record);
  return static_cast<std::ptrdiff_t>(records_.size()) - 1;
}

void MpcRunner::publish(const FeedbackPolicy& policy, std::ptrdiff_t record) {
  const double now = nsToSeconds(clock_.now());
  policies_.writeSlot() = policy;
  policies_.publish();
  num_published_.fetch_add(1, std::memory_order_acq_rel);
  if (record >= 0) {
    std::lock_guard<std::mutex> lock(records_mutex_);
    MpcCallRecord& entry = records_[static_cast<std::size_t>(record)];
    entry.published = true;
    entry.publish_time = now;
    if (has_published_) entry.replaced_policy_age = now - published_stamp_;
  }
  {
    std::lock_guard<std::mutex> lock(records_mutex_);
    if (last_record_.observation_time == policy.stamp()) {
      last_record_.published = true;
      last_record_.publish_time = now;
    }
  }
  has_published_ = true;
  published_stamp_ = policy.stamp();
}

void MpcRunner::trigger(double t, ConstVectorRef x) {
  if (mode_ != ClockMode::kLockstep) {
    throw std::logic_error(
        "mpc: trigger() is for lockstep mode; in real-time mode call "
        "setObservation()");
  }
  publishDue();
  const TimeNs triggered = clock_.now();
  solver_free_at_ = triggered + mpc_.settings().emulated_latency;
  const std::ptrdiff_t record = solveAndRecord(t, x);
  if (!mpc_.solver().result().policy_valid) return;
  // A newer solution supersedes one still in flight.
  pending_ = mpc_.plan();
  pending_record_ = record;
  pending_due_ = solver_free_at_;
  has_pending_ = true;
  publishDue();
}

bool MpcRunner::publishDue() {
  if (!has_pending_ || clock_.now() < pending_due_) return false;
  has_pending_ = false;
  publish(pending_, pending_record_);
  return true;
}

MpcCallRecord MpcRunner::lastRecord() const {
  std::lock_guard<std::mutex> lock(records_mutex_);
  return last_record_;
}

std::vector<MpcCallRecord> MpcRunner::records() const {
  std::lock_guard<std::mutex> lock(records_mutex_);
  return records_;
}

}  // namespace tether
