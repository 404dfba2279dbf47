#pragma once
// Gauss-Newton DDP (iLQR) on a discretized optimal control problem: LQ approximation along the
// nominal (parallel), backward Riccati pass with Levenberg-Marquardt regularization of the input
// Hessian (projected equalities eliminated in its null space), forward rollout under the new
// feedback policy with an Armijo line search on the merit, convergence tests. Failures are reported
// in SolverResult; the policy is never filled from non-finite numbers.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "robot_server/ocp/feedback_policy.hpp"
#include "robot_server/ocp/problem.hpp"
#include "robot_server/ocp/thread_pool.hpp"

namespace tether {

struct SolverSettings {
  double horizon = 1.0;                // s
  int num_nodes = 50;                  // N intervals of horizon / N; the policy has N + 1 nodes
  int max_iterations = 20;             // per solve()
  int num_threads = 2;                 // for the LQ approximation
  double merit_tolerance = 1e-9;       // converged when |merit change| <= tol max(1, |merit|)
  double constraint_tolerance = 1e-6;  // ... and the max equality violation is below this
  double regularization_min = 1e-9;    // first nonzero Levenberg-Marquardt value
  double regularization_max = 1e8;     // give up above
  double regularization_factor = 10.0;
  double armijo = 1e-4;      // sufficient decrease: merit change <= armijo * predicted change
  double step_factor = 0.5;  // backtracking
  double min_step = 1e-3;
  double projection_penalty = 1e3;  // merit weight of dt |g|^2 of projected equalities
  double rank_tolerance = 1e-9;     // relative pivot threshold for the projected input Jacobian

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

enum class SolverStatus {
  kNotSolved,
  kConverged,
  kMaxIterations,
  kLineSearchFailed,
  kRegularizationFailed,
  kRankDeficientConstraint,
  kNonFinite,
};

const char* solverStatusName(SolverStatus status);

struct IterationInfo {
  double merit = 0.0;  // after the iteration
  double cost = 0.0;
  double max_equality_violation = 0.0;
  double max_inequality_violation = 0.0;
  double step = 0.0;  // accepted alpha (0: none)
  double regularization = 0.0;
  double predicted_change = 0.0;
  double lq_ms = 0.0;
  double riccati_ms = 0.0;
  double line_search_ms = 0.0;
  int rollouts = 0;
};

struct SolverResult {
  SolverStatus status = SolverStatus::kNotSolved;
  std::string message;
  int iterations = 0;
  double initial_merit = 0.0;
  double merit = 0.0;
  double cost = 0.0;
  double max_equality_violation = 0.0;    // what convergence requires below the tolerance
  double max_inequality_violation = 0.0;  // tolerated by the relaxed barrier, reported
  std::vector<IterationInfo> history;

  /// True when the nominal and the gains are finite and belong together (gains from a backward pass
  /// at the nominal or the one before the accepted step): the policy can be used.
  bool policy_valid = false;
  bool ok() const {
    return status == SolverStatus::kConverged || status == SolverStatus::kMaxIterations;
  }
};

/// The DDP solver's data (Model/Data split): everything a solve writes, sized once at construction
/// from the problem, the number of nodes N and of workers, so that no solve allocates. Sizes use
/// nx, nu (the problem's), np (projected rows), nm (multiplier rows).
struct DdpWorkspace {
  DdpWorkspace(const OptimalControlProblem& problem, int num_nodes, int num_threads);

  // Per worker of the thread pool: its shared data, dynamics and term data (the LQ approximation's
  // worker w writes only worker_data[w]; rollouts and multiplier updates use worker_data[0]).
  std::vector<ProblemData> worker_data;

  // Nominal and candidate trajectories (setTimes, rolloutNominal, rolloutCandidate).
  Vector times;                        // N + 1: node times
  Matrix X, U;                         // nx x (N + 1), nu x N: the nominal
  Matrix X_new, U_new;                 // the same sizes: the line search's candidate
  Matrix multipliers;                  // nm x N: augmented Lagrangian multipliers (acceptStep)
  std::vector<StageValue> values;      // N + 1: the nominal's stage values
  std::vector<StageValue> values_new;  // N + 1: the candidate's
  StageValue total, total_new;         // their sums

  // LQ model (computeLqApproximation) and policy update (backwardPass).
  std::vector<LqNode> nodes;    // N + 1: each nx, nu, np
  Matrix k;                     // nu x N: feedforward
  Matrix K;                     // nu x (nx N): feedback gains, node n in columns [n nx, (n + 1) nx)
  double dV1 = 0.0, dV2 = 0.0;  // predicted change terms of the last backward pass
  int rank_deficient_node = -1;  // of the last kRankDeficient backward pass

  // Backward pass (formQFunction, computeGains, updateValueFunction).
  Vector Vx;               // nx: value function gradient
  Vector Qx, Qu;           // nx, nu: Q function gradients
  Vector Quu_k;            // nu: Quu k
  Vector dx;               // nx: the candidate's state deviation (rolloutCandidate)
  Vector u_tmp;            // nu: Qu + Quu a (projectNode)
  Matrix Vxx;              // nx x nx: value function Hessian
  Matrix Qxx;              // nx x nx
  Matrix Quu;              // nu x nu
  Matrix Qux;              // nu x nx
  Matrix Vxx_A;            // nx x nx: Vxx A
  Matrix Vxx_B;            // nx x nu: Vxx B
  Matrix Quu_K;            // nu x nx: Quu K
  Matrix T_xx;             // nx x nx: K' Qux
  Eigen::LLT<Matrix> llt;  // nu x nu: Quu + regularization

  // Projection of the equalities (projectNode, formOrthogonalFactor); empty when np = 0.
  Eigen::ColPivHouseholderQR<Matrix> qr;  // of D' (nu x m)
  Eigen::LLT<Matrix> llt_reduced;         // of the reduced Hessian H (r x r, r = nu - m)
  Matrix D_t;                             // nu x np: D'
  Matrix Q_full;                          // nu x nu: the QR's orthogonal factor [Q1, Z]
  Matrix P_c;                             // nu x nx: -D+ C
  Matrix W;                               // np x nx: R^-T P' C
  Matrix Quu_Z;                           // nu x nu (r columns used): Quu Z
  Matrix H;                               // nu x nu (r x r used): Z' Quu Z + regularization
  Matrix G;                               // nu x nx (r rows used): the reduced feedback
  Matrix Qux_tmp;                         // nu x nx: Qux + Quu P_c
  Vector a;                               // nu: -D+ e
  Vector y;                               // np: R^-T P' e
  Vector v;                               // nu (r used): the reduced feedforward
  Vector q_workspace;                     // nu: Householder scratch
};

class DdpSolver {
 public:
  DdpSolver(std::shared_ptr<const OptimalControlProblem> problem, SolverSettings settings);
  DdpSolver(const DdpSolver&) = delete;
  DdpSolver& operator=(const DdpSolver&) = delete;

  /// Rolls out u_guess (nu x N, open loop) from x0 at t0, then iterates.
  const SolverResult& solve(double t0, ConstVectorRef x0, ConstMatrixRef u_guess);
  /// Rolls out the guess policy in closed loop from x0 at t0 (the MPC warm start), then iterates.
  const SolverResult& solve(double t0, ConstVectorRef x0, const FeedbackPolicy& guess);

  // ---- step by step (MPC, benchmarks) ----
  void initialize(double t0, ConstVectorRef x0, ConstMatrixRef u_guess);
  void initialize(double t0, ConstVectorRef x0, const FeedbackPolicy& guess);
  /// Up to max_iterations iterations from the current nominal, the Levenberg-Marquardt
  /// regularization starting at initial_regularization (0: none until a step needs it).
  const SolverResult& iterate(int max_iterations, double initial_regularization = 0.0);
  void computeLqApproximation();
  enum class BackwardPassResult { kOk, kNotPositiveDefinite, kRankDeficient };
  BackwardPassResult backwardPass(double regularization);
  /// Rolls out u = u_bar + alpha k + K (x - x_bar) into the candidate; returns its merit (inf if
  /// not finite).
  double rolloutCandidate(double alpha);
  /// Makes the candidate the nominal.
  void acceptCandidate();

  /// Nominal, gains and node times as a policy with N + 1 nodes (the last input and gain held).
  void fillPolicy(FeedbackPolicy& policy) const;

  const OptimalControlProblem& problem() const { return *problem_; }
  const SolverSettings& settings() const { return settings_; }
  const SolverResult& result() const { return result_; }
  int numNodes() const { return N_; }
  double timeStep() const { return dt_; }
  const Vector& times() const { return ws_.times; }
  const Matrix& states() const { return ws_.X; }       // nx x (N + 1)
  const Matrix& inputs() const { return ws_.U; }       // nu x N
  const Matrix& feedforward() const { return ws_.k; }  // nu x N
  auto gain(int n) const { return ws_.K.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_); }
  const Matrix& multipliers() const { return ws_.multipliers; }  // multiplierRows x N
  const DdpWorkspace& workspace() const { return ws_; }
  double merit() const { return merit_; }
  /// Predicted cost change of a full step: dV1 + dV2 (from the last backward pass).
  double predictedChange(double alpha) const;

 private:
  double meritOf(const StageValue& total) const;
  void setTimes(double t0);
  double rolloutNominal(const std::function<void(int, ConstVectorRef, VectorRef)>& input_law);
  // Backward pass, node by node: Q = l + V' f, then the gains (projected equalities eliminated in
  // the null space of their input Jacobian), then V from Q under the new gains.
  void formQFunction(const LqNode& node);
  BackwardPassResult computeGains(int n, double regularization);
  BackwardPassResult projectNode(int n, double regularization);
  void formOrthogonalFactor(int m);
  void updateValueFunction(int n);
  /// backwardPass, the regularization raised until Quu is positive definite; false (the result
  /// failed) on a rank-deficient projection or beyond regularization_max.
  bool regularizedBackwardPass(double& regularization);
  /// Levenberg-Marquardt schedule: false when the raised value exceeds regularization_max.
  bool increaseRegularization(double& regularization) const;
  void decreaseRegularization(double& regularization) const;
  /// Armijo backtracking from alpha = 1; the accepted alpha (its rollout is the candidate).
  std::optional<double> lineSearch(double merit_before, IterationInfo& info);
  /// The candidate becomes the nominal; augmented Lagrangian multipliers updated along it.
  void acceptStep();
  /// alpha: the accepted step, 0 for none.
  bool stoppingCriteria(double merit_before, double predicted_full_step, double alpha) const;
  /// info completed with the nominal's merit and violations, appended to the history.
  void recordIteration(IterationInfo info);
  /// The nominal's merit, cost and violations into the result.
  void recordNominal();
  void fail(SolverStatus status, std::string message);

  std::shared_ptr<const OptimalControlProblem> problem_;
  SolverSettings settings_;
  int nx_, nu_, N_;
  double dt_;
  ThreadPool pool_;
  std::function<void(int, int, int)> lq_body_;
  DdpWorkspace ws_;
  double merit_ = 0.0;      // of the nominal
  bool has_gains_ = false;  // k, K belong to the nominal (or the one before the accepted step)
  SolverResult result_;
};

}  // namespace tether
