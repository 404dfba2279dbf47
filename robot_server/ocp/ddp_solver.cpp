#include "robot_server/ocp/ddp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "common/settings_table.hpp"

namespace tether {
namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

SteadyTime steadyNow() {
  return std::chrono::steady_clock::now();
}

double millisecondsSince(SteadyTime start) {
  return std::chrono::duration<double, std::milli>(steadyNow() - start).count();
}

using S = SolverSettings;

constexpr Bound kPositive{0.0, true, Bound::kInf, false, "must be finite and > 0"};
constexpr Bound kOpenUnit{0.0, true, 1.0, true, "must be in (0, 1)"};

constexpr SettingsField<SolverSettings> kSolverFields[] = {
    {"horizon", &S::horizon, kPositive},
    {"num_nodes", &S::num_nodes, Bound::atLeast(1.0, "must be >= 1")},
    {"max_iterations", &S::max_iterations, Bound::atLeast(0.0, "must be >= 0")},
    {"num_threads", &S::num_threads, Bound::atLeast(1.0, "must be >= 1")},
    {"merit_tolerance", &S::merit_tolerance, kPositive},
    {"constraint_tolerance", &S::constraint_tolerance, kPositive},
    {"regularization_min", &S::regularization_min, kPositive},
    {"regularization_max", &S::regularization_max, kPositive},
    {"regularization_factor", &S::regularization_factor,
     Bound{1.0, true, Bound::kInf, false, "must be > 1"}},
    {"armijo", &S::armijo, kOpenUnit},
    {"step_factor", &S::step_factor, kOpenUnit},
    {"min_step", &S::min_step, kPositive},
    {"projection_penalty", &S::projection_penalty, kPositive},
    {"rank_tolerance", &S::rank_tolerance, kPositive},
};

// No YAML file holds these (TeleopMpcSettings::toMpcSettings fills them): the table serves
// validate() alone, its keys the field names.
constexpr SettingsTable<SolverSettings> kSolverTable{"ocp: solver settings: ", kSolverFields};

std::shared_ptr<const OptimalControlProblem> requireProblem(
    std::shared_ptr<const OptimalControlProblem> problem) {
  if (!problem) throw std::invalid_argument("ocp: DdpSolver needs a problem");
  return problem;
}

/// M = (M + M') / 2 in place.
void symmetrize(Matrix& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j) {
    for (Eigen::Index i = j + 1; i < M.rows(); ++i) {
      const double mean = 0.5 * (M(i, j) + M(j, i));
      M(i, j) = mean;
      M(j, i) = mean;
    }
  }
}

}  // namespace

void SolverSettings::validate() const {
  checkFields(kSolverTable, *this);
}

const char* solverStatusName(SolverStatus status) {
  switch (status) {
    case SolverStatus::kNotSolved:
      return "not_solved";
    case SolverStatus::kConverged:
      return "converged";
    case SolverStatus::kMaxIterations:
      return "max_iterations";
    case SolverStatus::kLineSearchFailed:
      return "line_search_failed";
    case SolverStatus::kRegularizationFailed:
      return "regularization_failed";
    case SolverStatus::kRankDeficientConstraint:
      return "rank_deficient_constraint";
    case SolverStatus::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

DdpWorkspace::DdpWorkspace(const OptimalControlProblem& problem, int num_nodes, int num_threads)
    : llt(problem.inputDim()), qr(problem.inputDim(), problem.projectedRows()) {
  const int nx = problem.stateDim();
  const int nu = problem.inputDim();
  const int nm = problem.multiplierRows();
  const int np = problem.projectedRows();
  const int N = num_nodes;
  worker_data.reserve(static_cast<std::size_t>(num_threads));
  for (int w = 0; w < num_threads; ++w) worker_data.emplace_back(problem);
  times = Vector::Zero(N + 1);
  X = Matrix::Zero(nx, N + 1);
  X_new = X;
  U = Matrix::Zero(nu, N);
  U_new = U;
  multipliers = Matrix::Zero(nm, N);
  values.resize(static_cast<std::size_t>(N + 1));
  values_new.resize(static_cast<std::size_t>(N + 1));
  nodes.reserve(static_cast<std::size_t>(N + 1));
  for (int n = 0; n <= N; ++n) nodes.emplace_back(nx, nu, np);
  k = Matrix::Zero(nu, N);
  K = Matrix::Zero(nu, static_cast<Eigen::Index>(nx) * N);

  Vx.resize(nx);
  Qx.resize(nx);
  Qu.resize(nu);
  Quu_k.resize(nu);
  dx.resize(nx);
  u_tmp.resize(nu);
  Vxx.resize(nx, nx);
  Qxx.resize(nx, nx);
  Quu.resize(nu, nu);
  Qux.resize(nu, nx);
  Vxx_A.resize(nx, nx);
  Vxx_B.resize(nx, nu);
  Quu_K.resize(nu, nx);
  T_xx.resize(nx, nx);
  if (np > 0) {
    D_t.resize(nu, np);
    Q_full.resize(nu, nu);
    P_c.resize(nu, nx);
    W.resize(np, nx);
    Quu_Z.resize(nu, nu);
    H.resize(nu, nu);
    G.resize(nu, nx);
    Qux_tmp.resize(nu, nx);
    a.resize(nu);
    q_workspace.resize(nu);
    y.resize(np);
    v.resize(nu);
  }
}

DdpSolver::DdpSolver(std::shared_ptr<const OptimalControlProblem> problem, SolverSettings settings)
    : problem_(requireProblem(std::move(problem))),
      settings_((settings.validate(), settings)),
      nx_(problem_->stateDim()),
      nu_(problem_->inputDim()),
      N_(settings.num_nodes),
      dt_(settings.horizon / settings.num_nodes),
      pool_(settings.num_threads),
      ws_(*problem_, settings.num_nodes, settings.num_threads) {
  result_.history.reserve(static_cast<std::size_t>(std::max(settings_.max_iterations, 1)) + 64);

  lq_body_ = [this](int begin, int end, int worker) {
    ProblemData& data = ws_.worker_data[static_cast<std::size_t>(worker)];
    for (int n = begin; n < end; ++n) {
      if (n < N_) {
        approximateStage(*problem_, data, ws_.times(n), dt_, ws_.X.col(n), ws_.U.col(n),
                         ws_.multipliers.col(n), ws_.nodes[static_cast<std::size_t>(n)]);
      } else {
        approximateTerminal(*problem_, data, ws_.times(n), ws_.X.col(n),
                            ws_.nodes[static_cast<std::size_t>(n)]);
      }
    }
  };
}

double DdpSolver::meritOf(const StageValue& total) const {
  return total.cost + total.barrier + total.lagrangian +
         settings_.projection_penalty * total.projected_sq;
}

void DdpSolver::setTimes(double t0) {
  for (int n = 0; n <= N_; ++n) ws_.times(n) = t0 + n * dt_;
}

double DdpSolver::rolloutNominal(
    const std::function<void(int, ConstVectorRef, VectorRef)>& input_law) {
  ProblemData& data = ws_.worker_data[0];
  ws_.total = StageValue{};
  for (int n = 0; n < N_; ++n) {
    input_law(n, ws_.X.col(n), ws_.U.col(n));
    evaluateStage(*problem_, data, ws_.times(n), dt_, ws_.X.col(n), ws_.U.col(n),
                  ws_.multipliers.col(n), ws_.X.col(n + 1),
                  ws_.values[static_cast<std::size_t>(n)]);
    ws_.total.accumulate(ws_.values[static_cast<std::size_t>(n)]);
  }
  evaluateTerminal(*problem_, data, ws_.times(N_), ws_.X.col(N_),
                   ws_.values[static_cast<std::size_t>(N_)]);
  ws_.total.accumulate(ws_.values[static_cast<std::size_t>(N_)]);
  const bool finite = ws_.X.allFinite() && ws_.U.allFinite();
  merit_ = finite ? meritOf(ws_.total) : std::numeric_limits<double>::infinity();
  if (!std::isfinite(merit_)) merit_ = std::numeric_limits<double>::infinity();
  return merit_;
}

void DdpSolver::initialize(double t0, ConstVectorRef x0, ConstMatrixRef u_guess) {
  if (x0.size() != nx_ || u_guess.rows() != nu_ || u_guess.cols() != N_) {
    throw std::invalid_argument("ocp: DdpSolver::initialize: x0 must have " + std::to_string(nx_) +
                                " rows and u_guess must be " + std::to_string(nu_) + "x" +
                                std::to_string(N_) + " (got " + std::to_string(x0.size()) + ", " +
                                std::to_string(u_guess.rows()) + "x" +
                                std::to_string(u_guess.cols()) + ")");
  }
  setTimes(t0);
  ws_.multipliers.setZero();
  has_gains_ = false;
  ws_.X.col(0) = x0;
  rolloutNominal([&u_guess](int n, ConstVectorRef, VectorRef u) { u = u_guess.col(n); });
}

void DdpSolver::initialize(double t0, ConstVectorRef x0, const FeedbackPolicy& guess) {
  if (x0.size() != nx_ || guess.stateDim() != nx_ || guess.inputDim() != nu_ || guess.empty()) {
    throw std::invalid_argument("ocp: DdpSolver::initialize: x0 and the guess policy must have " +
                                std::to_string(nx_) + " states and " + std::to_string(nu_) +
                                " inputs");
  }
  // Shift the augmented Lagrangian multipliers with the horizon.
  const long shift = std::lround((t0 - ws_.times(0)) / dt_);
  for (int n = 0; n < N_; ++n) {
    const long from = n + shift;
    if (shift >= 0 && from < N_) {
      ws_.multipliers.col(n) = ws_.multipliers.col(from);
    } else {
      ws_.multipliers.col(n).setZero();
    }
  }
  setTimes(t0);
  has_gains_ = false;
  ws_.X.col(0) = x0;
  rolloutNominal(
      [this, &guess](int n, ConstVectorRef x, VectorRef u) { guess.evaluate(ws_.times(n), x, u); });
}

const SolverResult& DdpSolver::solve(double t0, ConstVectorRef x0, ConstMatrixRef u_guess) {
  initialize(t0, x0, u_guess);
  return iterate(settings_.max_iterations);
}

const SolverResult& DdpSolver::solve(double t0, ConstVectorRef x0, const FeedbackPolicy& guess) {
  initialize(t0, x0, guess);
  return iterate(settings_.max_iterations);
}

void DdpSolver::computeLqApproximation() {
  pool_.parallelFor(N_ + 1, lq_body_);
}

void DdpSolver::formOrthogonalFactor(int m) {
  // Q = H_0 H_1 ... ws_.H{m-1} applied to the identity, reflector by reflector (no allocation).
  ws_.Q_full.setIdentity();
  for (int k = m - 1; k >= 0; --k) {
    const Eigen::Index corner = nu_ - k;
    ws_.Q_full.bottomRightCorner(corner, corner)
        .applyHouseholderOnTheLeft(ws_.qr.matrixQR().col(k).tail(corner - 1),
                                   ws_.qr.hCoeffs().coeff(k), ws_.q_workspace.data());
  }
}

DdpSolver::BackwardPassResult DdpSolver::projectNode(int n, double regularization) {
  const LqNode& node = ws_.nodes[static_cast<std::size_t>(n)];
  const int m = node.num_projected;
  const int r = nu_ - m;
  // D' P = Q1 R (column-pivoted QR): D+ = Q1 R^-T P', null space of D = Q2.
  ws_.D_t.leftCols(m) = node.D.topRows(m).transpose();
  ws_.qr.setThreshold(settings_.rank_tolerance);
  ws_.qr.compute(ws_.D_t.leftCols(m));
  if (ws_.qr.rank() < m) return BackwardPassResult::kRankDeficient;
  formOrthogonalFactor(m);
  const auto R = ws_.qr.matrixR().topLeftCorner(m, m).template triangularView<Eigen::Upper>();
  const auto Q1 = ws_.Q_full.leftCols(m);
  const auto Z = ws_.Q_full.rightCols(r);
  // a = -D+ e, P_c = -D+ C: the minimum-norm input correction restoring C dx + D du + e = 0.
  ws_.y.head(m) = ws_.qr.colsPermutation().transpose() * node.e.head(m);
  R.transpose().solveInPlace(ws_.y.head(m));
  ws_.a.noalias() = -1.0 * (Q1 * ws_.y.head(m));
  ws_.W.topRows(m) = ws_.qr.colsPermutation().transpose() * node.C.topRows(m);
  R.transpose().solveInPlace(ws_.W.topRows(m));
  ws_.P_c.noalias() = -1.0 * (Q1 * ws_.W.topRows(m));
  auto k = ws_.k.col(n);
  auto K = ws_.K.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_);
  k = ws_.a;
  K = ws_.P_c;
  if (r == 0) return BackwardPassResult::kOk;
  // Reduced problem in du = a + P_c dx + Z v: H v = -(g + G dx).
  auto H = ws_.H.topLeftCorner(r, r);
  auto Quu_Z = ws_.Quu_Z.leftCols(r);
  Quu_Z.noalias() = ws_.Quu * Z;
  H.noalias() = Z.transpose() * Quu_Z;
  H.diagonal().array() += regularization;
  ws_.llt_reduced.compute(H);
  if (ws_.llt_reduced.info() != Eigen::Success) return BackwardPassResult::kNotPositiveDefinite;
  ws_.u_tmp = ws_.Qu;
  ws_.u_tmp.noalias() += ws_.Quu * ws_.a;
  auto v = ws_.v.head(r);
  v.noalias() = -1.0 * (Z.transpose() * ws_.u_tmp);
  ws_.llt_reduced.solveInPlace(v);
  ws_.Qux_tmp = ws_.Qux;
  ws_.Qux_tmp.noalias() += ws_.Quu * ws_.P_c;
  auto G = ws_.G.topRows(r);
  G.noalias() = -1.0 * (Z.transpose() * ws_.Qux_tmp);
  ws_.llt_reduced.solveInPlace(G);
  k.noalias() += Z * v;
  K.noalias() += Z * G;
  return BackwardPassResult::kOk;
}

void DdpSolver::updateValueFunction(int n) {
  const auto k = ws_.k.col(n);
  const auto K = ws_.K.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_);
  // With du = k + K dx substituted into the (unregularized) Q function.
  ws_.Quu_k.noalias() = ws_.Quu * k;
  ws_.Quu_K.noalias() = ws_.Quu * K;
  ws_.dV1 += k.dot(ws_.Qu);
  ws_.dV2 += 0.5 * k.dot(ws_.Quu_k);
  ws_.Vx = ws_.Qx;
  ws_.Vx.noalias() += K.transpose() * ws_.Quu_k;
  ws_.Vx.noalias() += K.transpose() * ws_.Qu;
  ws_.Vx.noalias() += ws_.Qux.transpose() * k;
  ws_.Vxx = ws_.Qxx;
  ws_.Vxx.noalias() += K.transpose() * ws_.Quu_K;
  ws_.T_xx.noalias() = K.transpose() * ws_.Qux;
  ws_.Vxx += ws_.T_xx;
  ws_.Vxx += ws_.T_xx.transpose();
  symmetrize(ws_.Vxx);
}

void DdpSolver::formQFunction(const LqNode& node) {
  ws_.Qx = node.cost.dx;
  ws_.Qx.noalias() += node.A.transpose() * ws_.Vx;
  ws_.Qu = node.cost.du;
  ws_.Qu.noalias() += node.B.transpose() * ws_.Vx;
  ws_.Vxx_A.noalias() = ws_.Vxx * node.A;
  ws_.Vxx_B.noalias() = ws_.Vxx * node.B;
  ws_.Qxx = node.cost.dxx;
  ws_.Qxx.noalias() += node.A.transpose() * ws_.Vxx_A;
  ws_.Quu = node.cost.duu;
  ws_.Quu.noalias() += node.B.transpose() * ws_.Vxx_B;
  ws_.Qux = node.cost.dux;
  ws_.Qux.noalias() += node.B.transpose() * ws_.Vxx_A;
}

DdpSolver::BackwardPassResult DdpSolver::computeGains(int n, double regularization) {
  ws_.llt.compute(ws_.Quu + regularization * Matrix::Identity(nu_, nu_));
  if (ws_.llt.info() != Eigen::Success) return BackwardPassResult::kNotPositiveDefinite;
  auto k = ws_.k.col(n);
  auto K = ws_.K.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_);
  k = -ws_.Qu;
  ws_.llt.solveInPlace(k);
  K = -ws_.Qux;
  ws_.llt.solveInPlace(K);
  return BackwardPassResult::kOk;
}

DdpSolver::BackwardPassResult DdpSolver::backwardPass(double regularization) {
  const LqNode& terminal = ws_.nodes[static_cast<std::size_t>(N_)];
  ws_.Vx = terminal.cost.dx;
  ws_.Vxx = terminal.cost.dxx;
  ws_.dV1 = 0.0;
  ws_.dV2 = 0.0;
  ws_.rank_deficient_node = -1;
  for (int n = N_ - 1; n >= 0; --n) {
    const LqNode& node = ws_.nodes[static_cast<std::size_t>(n)];
    formQFunction(node);
    const BackwardPassResult gains =
        node.num_projected > 0 ? projectNode(n, regularization) : computeGains(n, regularization);
    if (gains == BackwardPassResult::kRankDeficient) ws_.rank_deficient_node = n;
    if (gains != BackwardPassResult::kOk) return gains;
    updateValueFunction(n);
    if (!std::isfinite(ws_.Vxx(0, 0)) || !std::isfinite(ws_.Vx(0))) {
      return BackwardPassResult::kNotPositiveDefinite;
    }
  }
  if (!ws_.k.allFinite() || !ws_.K.allFinite() || !ws_.Vxx.allFinite()) {
    return BackwardPassResult::kNotPositiveDefinite;
  }
  return BackwardPassResult::kOk;
}

bool DdpSolver::increaseRegularization(double& regularization) const {
  regularization =
      std::max(regularization * settings_.regularization_factor, settings_.regularization_min);
  return !(regularization > settings_.regularization_max);
}

void DdpSolver::decreaseRegularization(double& regularization) const {
  regularization /= settings_.regularization_factor;
  if (regularization < settings_.regularization_min) regularization = 0.0;
}

bool DdpSolver::regularizedBackwardPass(double& regularization) {
  for (;;) {
    const BackwardPassResult pass = backwardPass(regularization);
    if (pass == BackwardPassResult::kOk) {
      has_gains_ = true;
      return true;
    }
    if (pass == BackwardPassResult::kRankDeficient) {
      const double t = ws_.times(ws_.rank_deficient_node);
      has_gains_ = false;
      fail(SolverStatus::kRankDeficientConstraint,
           "ocp: projected equality " + problem_->activeProjectedNames(t) + " at node " +
               std::to_string(ws_.rank_deficient_node) + " (t = " + std::to_string(t) +
               " s): the input Jacobian dg/du does not have full row rank, which projection "
               "needs; use an augmented Lagrangian equality for constraints on the state only");
      return false;
    }
    if (!increaseRegularization(regularization)) {
      has_gains_ = false;
      fail(SolverStatus::kRegularizationFailed,
           "ocp: the input Hessian stayed indefinite up to regularization " +
               std::to_string(settings_.regularization_max));
      return false;
    }
  }
}

double DdpSolver::predictedChange(double alpha) const {
  // Cost model plus the linearized decrease of the projection penalty |(1 - alpha) g|^2.
  return alpha * ws_.dV1 + alpha * alpha * ws_.dV2 -
         settings_.projection_penalty * (2.0 * alpha - alpha * alpha) * ws_.total.projected_sq;
}

double DdpSolver::rolloutCandidate(double alpha) {
  ProblemData& data = ws_.worker_data[0];
  ws_.total_new = StageValue{};
  ws_.X_new.col(0) = ws_.X.col(0);
  for (int n = 0; n < N_; ++n) {
    ws_.dx = ws_.X_new.col(n) - ws_.X.col(n);
    auto u = ws_.U_new.col(n);
    u = ws_.U.col(n) + alpha * ws_.k.col(n);
    u.noalias() += ws_.K.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_) * ws_.dx;
    evaluateStage(*problem_, data, ws_.times(n), dt_, ws_.X_new.col(n), u, ws_.multipliers.col(n),
                  ws_.X_new.col(n + 1), ws_.values_new[static_cast<std::size_t>(n)]);
    if (!ws_.X_new.col(n + 1).allFinite()) return std::numeric_limits<double>::infinity();
    ws_.total_new.accumulate(ws_.values_new[static_cast<std::size_t>(n)]);
  }
  evaluateTerminal(*problem_, data, ws_.times(N_), ws_.X_new.col(N_),
                   ws_.values_new[static_cast<std::size_t>(N_)]);
  ws_.total_new.accumulate(ws_.values_new[static_cast<std::size_t>(N_)]);
  const double merit = meritOf(ws_.total_new);
  return std::isfinite(merit) ? merit : std::numeric_limits<double>::infinity();
}

void DdpSolver::acceptCandidate() {
  ws_.X.swap(ws_.X_new);
  ws_.U.swap(ws_.U_new);
  ws_.values.swap(ws_.values_new);
  ws_.total = ws_.total_new;
  merit_ = meritOf(ws_.total);
}

void DdpSolver::fail(SolverStatus status, std::string message) {
  result_.status = status;
  result_.message = std::move(message);
}

std::optional<double> DdpSolver::lineSearch(double merit_before, IterationInfo& info) {
  double alpha = 1.0;
  while (alpha >= settings_.min_step) {
    const double candidate = rolloutCandidate(alpha);
    ++info.rollouts;
    const double predicted = std::min(predictedChange(alpha), 0.0);
    if (candidate - merit_before <= settings_.armijo * predicted) {
      info.predicted_change = predicted;
      return alpha;
    }
    alpha *= settings_.step_factor;
  }
  return std::nullopt;
}

void DdpSolver::acceptStep() {
  acceptCandidate();
  if (problem_->multiplierRows() == 0) return;
  ProblemData& data = ws_.worker_data[0];
  for (int n = 0; n < N_; ++n) {
    updateMultipliers(*problem_, data, ws_.times(n), ws_.X.col(n), ws_.U.col(n),
                      ws_.multipliers.col(n));
  }
  rolloutNominal([this](int n, ConstVectorRef, VectorRef u) { u = ws_.U.col(n); });
}

bool DdpSolver::stoppingCriteria(double merit_before, double predicted_full_step,
                                 double alpha) const {
  // Converged when the model predicted no further decrease (stationary), or a full step changed
  // the merit by less than the tolerance; and the constraints hold. With augmented Lagrangian
  // terms the merit moves with the multipliers, so only the first test applies.
  const double scale = std::max(1.0, std::abs(merit_before));
  const bool stationary = -predicted_full_step <= settings_.merit_tolerance * scale;
  const bool settled = problem_->multiplierRows() == 0 && alpha == 1.0 &&
                       std::abs(merit_before - merit_) <= settings_.merit_tolerance * scale;
  return (stationary || settled) &&
         ws_.total.max_equality_violation <= settings_.constraint_tolerance;
}

void DdpSolver::recordIteration(IterationInfo info) {
  info.merit = merit_;
  info.cost = ws_.total.cost;
  info.max_equality_violation = ws_.total.max_equality_violation;
  info.max_inequality_violation = ws_.total.max_inequality_violation;
  result_.history.push_back(info);
}

void DdpSolver::recordNominal() {
  result_.merit = merit_;
  result_.cost = ws_.total.cost;
  result_.max_equality_violation = ws_.total.max_equality_violation;
  result_.max_inequality_violation = ws_.total.max_inequality_violation;
}

const SolverResult& DdpSolver::iterate(int max_iterations, double initial_regularization) {
  result_.status = SolverStatus::kNotSolved;
  result_.message.clear();
  result_.iterations = 0;
  result_.history.clear();
  result_.initial_merit = merit_;
  recordNominal();
  result_.policy_valid = false;
  if (!std::isfinite(merit_)) {
    fail(SolverStatus::kNonFinite, "ocp: the rollout of the initial guess from x0 at t = " +
                                       std::to_string(ws_.times(0)) + " s is not finite");
    return result_;
  }
  result_.status = SolverStatus::kMaxIterations;
  double regularization = initial_regularization;
  bool need_lq = true;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    IterationInfo info;
    SteadyTime start = steadyNow();
    if (need_lq) computeLqApproximation();
    info.lq_ms = millisecondsSince(start);

    start = steadyNow();
    if (!regularizedBackwardPass(regularization)) return result_;  // failed, no usable gains
    info.riccati_ms = millisecondsSince(start);
    info.regularization = regularization;

    start = steadyNow();
    const double merit_before = merit_;
    const std::optional<double> alpha = lineSearch(merit_before, info);
    info.line_search_ms = millisecondsSince(start);
    ++result_.iterations;

    // A step not taken leaves the nominal as it was: the stationarity test still applies.
    const double predicted_full_step = predictedChange(1.0);
    if (alpha) {
      acceptStep();
      info.step = *alpha;
    }
    recordIteration(info);
    if (stoppingCriteria(merit_before, predicted_full_step, alpha.value_or(0.0))) {
      result_.status = SolverStatus::kConverged;
      break;
    }
    if (alpha) {
      decreaseRegularization(regularization);
      need_lq = true;
    } else if (increaseRegularization(regularization)) {
      need_lq = false;  // the same LQ model, a more conservative step
    } else {
      fail(SolverStatus::kLineSearchFailed,
           "ocp: no step along the search direction decreased the merit (down to alpha = " +
               std::to_string(settings_.min_step) + ", regularization up to " +
               std::to_string(settings_.regularization_max) + ")");
      break;
    }
  }
  recordNominal();
  result_.policy_valid = has_gains_ && ws_.X.allFinite() && ws_.U.allFinite();
  return result_;
}

void DdpSolver::fillPolicy(FeedbackPolicy& policy) const {
  policy.resize(nx_, nu_, N_ + 1);
  policy.times() = ws_.times;
  policy.nominalStates() = ws_.X;
  policy.nominalInputs().leftCols(N_) = ws_.U;
  policy.nominalInputs().col(N_) = ws_.U.col(N_ - 1);
  const Eigen::Index nK = static_cast<Eigen::Index>(nx_) * N_;
  if (has_gains_) {
    policy.gains().leftCols(nK) = ws_.K;
    policy.gains().rightCols(nx_) = ws_.K.rightCols(nx_);
  } else {
    policy.gains().setZero();
  }
}

}  // namespace tether
