#pragma once
// Real-time iteration MPC without threads: each update takes the newest observation (t, x), warm
// starts from the previous plan shifted to t (closed-loop rollout under it), runs a few solver
// iterations and keeps the result as the new plan when it is usable. When the warm-started solve
// fails, the same call restarts from the measured state and the cold-start inputs (the nominal's)
// with the regularization raised; when that fails too, the plan is dropped and the next call is a
// cold start: a failed solve never leaves the MPC iterating on a plan it cannot improve.

#include <cstdint>
#include <memory>
#include <string>

#include "common/clock.hpp"
#include "robot_server/ocp/ddp_solver.hpp"

namespace tether {

struct MpcSettings {
  SolverSettings solver;
  int iterations_per_call = 1;           // warm-started calls
  int cold_start_iterations = 20;        // the first call, after reset(), and a restart
  double restart_regularization = 1e-3;  // a restart's initial Levenberg-Marquardt value
  TimeNs emulated_latency = 0;           // lockstep: how long a solution takes to become visible
  std::size_t max_records = 100000;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

class RealTimeIterationMpc {
 public:
  /// u_cold_start (nu x N): the open-loop guess of a cold start.
  RealTimeIterationMpc(std::shared_ptr<const OptimalControlProblem> problem, MpcSettings settings,
                       Matrix u_cold_start);

  /// One MPC call at observation (t, x). The plan is replaced when the result's policy is valid.
  /// A failed warm-started solve is restarted within the call (restarts(), restartReason()).
  const SolverResult& update(double t, ConstVectorRef x);
  /// Only the warm start of the next update: the closed-loop rollout under the plan from (t, x),
  /// without iterations (for inspection and tests).
  void warmStart(double t, ConstVectorRef x);
  /// Forgets the plan: the next update is a cold start.
  void reset() { has_plan_ = false; }

  bool hasPlan() const { return has_plan_; }
  /// Restarts so far (warm-started solves that failed), those that gave a usable plan, and why the
  /// last one was needed (the failed solve's message).
  std::uint64_t restarts() const { return restarts_; }
  std::uint64_t recoveries() const { return recoveries_; }
  const std::string& restartReason() const { return restart_reason_; }
  const FeedbackPolicy& plan() const { return plan_; }
  const DdpSolver& solver() const { return solver_; }
  const MpcSettings& settings() const { return settings_; }

 private:
  MpcSettings settings_;
  DdpSolver solver_;
  Matrix u_cold_start_;
  FeedbackPolicy plan_;
  bool has_plan_ = false;
  std::uint64_t next_id_ = 1;
  std::uint64_t restarts_ = 0;
  std::uint64_t recoveries_ = 0;
  std::string restart_reason_;
};

}  // namespace tether
