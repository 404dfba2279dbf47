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

DdpSolver::DdpSolver(std::shared_ptr<const OptimalControlProblem> problem, SolverSettings settings)
    : problem_(requireProblem(std::move(problem))),
      settings_((settings.validate(), settings)),
      nx_(problem_->stateDim()),
      nu_(problem_->inputDim()),
      N_(settings.num_nodes),
      dt_(settings.horizon / settings.num_nodes),
      pool_(settings.num_threads),
      llt_(nu_),
      qr_(nu_, problem_->projectedRows()) {
  const int nm = problem_->multiplierRows();
  const int np = problem_->projectedRows();
  data_.reserve(static_cast<std::size_t>(settings_.num_threads));
  for (int w = 0; w < settings_.num_threads; ++w) data_.emplace_back(*problem_);
  times_ = Vector::Zero(N_ + 1);
  X_ = Matrix::Zero(nx_, N_ + 1);
  X_new_ = X_;
  U_ = Matrix::Zero(nu_, N_);
  U_new_ = U_;
  multipliers_ = Matrix::Zero(nm, N_);
  values_.resize(static_cast<std::size_t>(N_ + 1));
  values_new_.resize(static_cast<std::size_t>(N_ + 1));
  nodes_.reserve(static_cast<std::size_t>(N_ + 1));
  for (int n = 0; n <= N_; ++n) nodes_.emplace_back(nx_, nu_, np);
  k_ = Matrix::Zero(nu_, N_);
  K_ = Matrix::Zero(nu_, static_cast<Eigen::Index>(nx_) * N_);

  Vx_.resize(nx_);
  Qx_.resize(nx_);
  Qu_.resize(nu_);
  Quu_k_.resize(nu_);
  dx_.resize(nx_);
  u_tmp_.resize(nu_);
  Vxx_.resize(nx_, nx_);
  Qxx_.resize(nx_, nx_);
  Quu_.resize(nu_, nu_);
  Qux_.resize(nu_, nx_);
  Vxx_A_.resize(nx_, nx_);
  Vxx_B_.resize(nx_, nu_);
  Quu_K_.resize(nu_, nx_);
  T_xx_.resize(nx_, nx_);
  if (np > 0) {
    D_t_.resize(nu_, np);
    Q_full_.resize(nu_, nu_);
    P_c_.resize(nu_, nx_);
    W_.resize(np, nx_);
    Quu_Z_.resize(nu_, nu_);
    H_.resize(nu_, nu_);
    G_.resize(nu_, nx_);
    Qux_tmp_.resize(nu_, nx_);
    a_.resize(nu_);
    q_workspace_.resize(nu_);
    y_.resize(np);
    v_.resize(nu_);
  }
  result_.history.reserve(static_cast<std::size_t>(std::max(settings_.max_iterations, 1)) + 64);

  lq_body_ = [this](int begin, int end, int worker) {
    ProblemData& data = data_[static_cast<std::size_t>(worker)];
    for (int n = begin; n < end; ++n) {
      if (n < N_) {
        approximateStage(*problem_, data, times_(n), dt_, X_.col(n), U_.col(n), multipliers_.col(n),
                         nodes_[static_cast<std::size_t>(n)]);
      } else {
        approximateTerminal(*problem_, data, times_(n), X_.col(n),
                            nodes_[static_cast<std::size_t>(n)]);
      }
    }
  };
}

double DdpSolver::meritOf(const StageValue& total) const {
  return total.cost + total.barrier + total.lagrangian +
         settings_.projection_penalty * total.projected_sq;
}

void DdpSolver::setTimes(double t0) {
  for (int n = 0; n <= N_; ++n) times_(n) = t0 + n * dt_;
}

double DdpSolver::rolloutNominal(
    const std::function<void(int, ConstVectorRef, VectorRef)>& input_law) {
  ProblemData& data = data_[0];
  total_ = StageValue{};
  for (int n = 0; n < N_; ++n) {
    input_law(n, X_.col(n), U_.col(n));
    evaluateStage(*problem_, data, times_(n), dt_, X_.col(n), U_.col(n), multipliers_.col(n),
                  X_.col(n + 1), values_[static_cast<std::size_t>(n)]);
    total_.accumulate(values_[static_cast<std::size_t>(n)]);
  }
  evaluateTerminal(*problem_, data, times_(N_), X_.col(N_), values_[static_cast<std::size_t>(N_)]);
  total_.accumulate(values_[static_cast<std::size_t>(N_)]);
  const bool finite = X_.allFinite() && U_.allFinite();
  merit_ = finite ? meritOf(total_) : std::numeric_limits<double>::infinity();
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
  multipliers_.setZero();
  has_gains_ = false;
  X_.col(0) = x0;
  rolloutNominal([&u_guess](int n, ConstVectorRef, VectorRef u) { u = u_guess.col(n); });
}

void DdpSolver::initialize(double t0, ConstVectorRef x0, const FeedbackPolicy& guess) {
  if (x0.size() != nx_ || guess.stateDim() != nx_ || guess.inputDim() != nu_ || guess.empty()) {
    throw std::invalid_argument("ocp: DdpSolver::initialize: x0 and the guess policy must have " +
                                std::to_string(nx_) + " states and " + std::to_string(nu_) +
                                " inputs");
  }
  // Shift the augmented Lagrangian multipliers with the horizon.
  const long shift = std::lround((t0 - times_(0)) / dt_);
  for (int n = 0; n < N_; ++n) {
    const long from = n + shift;
    if (shift >= 0 && from < N_) {
      multipliers_.col(n) = multipliers_.col(from);
    } else {
      multipliers_.col(n).setZero();
    }
  }
  setTimes(t0);
  has_gains_ = false;
  X_.col(0) = x0;
  rolloutNominal(
      [this, &guess](int n, ConstVectorRef x, VectorRef u) { guess.evaluate(times_(n), x, u); });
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
  // Q = H_0 H_1 ... H_{m-1} applied to the identity, reflector by reflector (no allocation).
  Q_full_.setIdentity();
  for (int k = m - 1; k >= 0; --k) {
    const Eigen::Index corner = nu_ - k;
    Q_full_.bottomRightCorner(corner, corner)
        .applyHouseholderOnTheLeft(qr_.matrixQR().col(k).tail(corner - 1), qr_.hCoeffs().coeff(k),
                                   q_workspace_.data());
  }
}

DdpSolver::BackwardPassResult DdpSolver::projectNode(int n, double regularization) {
  const LqNode& node = nodes_[static_cast<std::size_t>(n)];
  const int m = node.num_projected;
  const int r = nu_ - m;
  // D' P = Q1 R (column-pivoted QR): D+ = Q1 R^-T P', null space of D = Q2.
  D_t_.leftCols(m) = node.D.topRows(m).transpose();
  qr_.setThreshold(settings_.rank_tolerance);
  qr_.compute(D_t_.leftCols(m));
  if (qr_.rank() < m) return BackwardPassResult::kRankDeficient;
  formOrthogonalFactor(m);
  const auto R = qr_.matrixR().topLeftCorner(m, m).template triangularView<Eigen::Upper>();
  const auto Q1 = Q_full_.leftCols(m);
  const auto Z = Q_full_.rightCols(r);
  // a = -D+ e, P_c = -D+ C: the minimum-norm input correction restoring C dx + D du + e = 0.
  y_.head(m) = qr_.colsPermutation().transpose() * node.e.head(m);
  R.transpose().solveInPlace(y_.head(m));
  a_.noalias() = -1.0 * (Q1 * y_.head(m));
  W_.topRows(m) = qr_.colsPermutation().transpose() * node.C.topRows(m);
  R.transpose().solveInPlace(W_.topRows(m));
  P_c_.noalias() = -1.0 * (Q1 * W_.topRows(m));
  auto k = k_.col(n);
  auto K = K_.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_);
  k = a_;
  K = P_c_;
  if (r == 0) return BackwardPassResult::kOk;
  // Reduced problem in du = a + P_c dx + Z v: H v = -(g + G dx).
  auto H = H_.topLeftCorner(r, r);
  auto Quu_Z = Quu_Z_.leftCols(r);
  Quu_Z.noalias() = Quu_ * Z;
  H.noalias() = Z.transpose() * Quu_Z;
  H.diagonal().array() += regularization;
  llt_reduced_.compute(H);
  if (llt_reduced_.info() != Eigen::Success) return BackwardPassResult::kNotPositiveDefinite;
  u_tmp_ = Qu_;
  u_tmp_.noalias() += Quu_ * a_;
  auto v = v_.head(r);
  v.noalias() = -1.0 * (Z.transpose() * u_tmp_);
  llt_reduced_.solveInPlace(v);
  Qux_tmp_ = Qux_;
  Qux_tmp_.noalias() += Quu_ * P_c_;
  auto G = G_.topRows(r);
  G.noalias() = -1.0 * (Z.transpose() * Qux_tmp_);
  llt_reduced_.solveInPlace(G);
  k.noalias() += Z * v;
  K.noalias() += Z * G;
  return BackwardPassResult::kOk;
}

void DdpSolver::updateValueFunction(int n) {
  const auto k = k_.col(n);
  const auto K = K_.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_);
  // With du = k + K dx substituted into the (unregularized) Q function.
  Quu_k_.noalias() = Quu_ * k;
  Quu_K_.noalias() = Quu_ * K;
  dV1_ += k.dot(Qu_);
  dV2_ += 0.5 * k.dot(Quu_k_);
  Vx_ = Qx_;
  Vx_.noalias() += K.transpose() * Quu_k_;
  Vx_.noalias() += K.transpose() * Qu_;
  Vx_.noalias() += Qux_.transpose() * k;
  Vxx_ = Qxx_;
  Vxx_.noalias() += K.transpose() * Quu_K_;
  T_xx_.noalias() = K.transpose() * Qux_;
  Vxx_ += T_xx_;
  Vxx_ += T_xx_.transpose();
  symmetrize(Vxx_);
}

void DdpSolver::formQFunction(const LqNode& node) {
  Qx_ = node.cost.dx;
  Qx_.noalias() += node.A.transpose() * Vx_;
  Qu_ = node.cost.du;
  Qu_.noalias() += node.B.transpose() * Vx_;
  Vxx_A_.noalias() = Vxx_ * node.A;
  Vxx_B_.noalias() = Vxx_ * node.B;
  Qxx_ = node.cost.dxx;
  Qxx_.noalias() += node.A.transpose() * Vxx_A_;
  Quu_ = node.cost.duu;
  Quu_.noalias() += node.B.transpose() * Vxx_B_;
  Qux_ = node.cost.dux;
  Qux_.noalias() += node.B.transpose() * Vxx_A_;
}

DdpSolver::BackwardPassResult DdpSolver::computeGains(int n, double regularization) {
  llt_.compute(Quu_ + regularization * Matrix::Identity(nu_, nu_));
  if (llt_.info() != Eigen::Success) return BackwardPassResult::kNotPositiveDefinite;
  auto k = k_.col(n);
  auto K = K_.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_);
  k = -Qu_;
  llt_.solveInPlace(k);
  K = -Qux_;
  llt_.solveInPlace(K);
  return BackwardPassResult::kOk;
}

DdpSolver::BackwardPassResult DdpSolver::backwardPass(double regularization) {
  const LqNode& terminal = nodes_[static_cast<std::size_t>(N_)];
  Vx_ = terminal.cost.dx;
  Vxx_ = terminal.cost.dxx;
  dV1_ = 0.0;
  dV2_ = 0.0;
  rank_deficient_node_ = -1;
  for (int n = N_ - 1; n >= 0; --n) {
    const LqNode& node = nodes_[static_cast<std::size_t>(n)];
    formQFunction(node);
    const BackwardPassResult gains =
        node.num_projected > 0 ? projectNode(n, regularization) : computeGains(n, regularization);
    if (gains == BackwardPassResult::kRankDeficient) rank_deficient_node_ = n;
    if (gains != BackwardPassResult::kOk) return gains;
    updateValueFunction(n);
    if (!std::isfinite(Vxx_(0, 0)) || !std::isfinite(Vx_(0))) {
      return BackwardPassResult::kNotPositiveDefinite;
    }
  }
  if (!k_.allFinite() || !K_.allFinite() || !Vxx_.allFinite()) {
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
      const double t = times_(rank_deficient_node_);
      has_gains_ = false;
      fail(SolverStatus::kRankDeficientConstraint,
           "ocp: projected equality " + problem_->activeProjectedNames(t) + " at node " +
               std::to_string(rank_deficient_node_) + " (t = " + std::to_string(t) +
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
  return alpha * dV1_ + alpha * alpha * dV2_ -
         settings_.projection_penalty * (2.0 * alpha - alpha * alpha) * total_.projected_sq;
}

double DdpSolver::rolloutCandidate(double alpha) {
  ProblemData& data = data_[0];
  total_new_ = StageValue{};
  X_new_.col(0) = X_.col(0);
  for (int n = 0; n < N_; ++n) {
    dx_ = X_new_.col(n) - X_.col(n);
    auto u = U_new_.col(n);
    u = U_.col(n) + alpha * k_.col(n);
    u.noalias() += K_.middleCols(static_cast<Eigen::Index>(n) * nx_, nx_) * dx_;
    evaluateStage(*problem_, data, times_(n), dt_, X_new_.col(n), u, multipliers_.col(n),
                  X_new_.col(n + 1), values_new_[static_cast<std::size_t>(n)]);
    if (!X_new_.col(n + 1).allFinite()) return std::numeric_limits<double>::infinity();
    total_new_.accumulate(values_new_[static_cast<std::size_t>(n)]);
  }
  evaluateTerminal(*problem_, data, times_(N_), X_new_.col(N_),
                   values_new_[static_cast<std::size_t>(N_)]);
  total_new_.accumulate(values_new_[static_cast<std::size_t>(N_)]);
  const double merit = meritOf(total_new_);
  return std::isfinite(merit) ? merit : std::numeric_limits<double>::infinity();
}

void DdpSolver::acceptCandidate() {
  X_.swap(X_new_);
  U_.swap(U_new_);
  values_.swap(values_new_);
  total_ = total_new_;
  merit_ = meritOf(total_);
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
  ProblemData& data = data_[0];
  for (int n = 0; n < N_; ++n) {
    updateMultipliers(*problem_, data, times_(n), X_.col(n), U_.col(n), multipliers_.col(n));
  }
  rolloutNominal([this](int n, ConstVectorRef, VectorRef u) { u = U_.col(n); });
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
  return (stationary || settled) && total_.max_equality_violation <= settings_.constraint_tolerance;
}

void DdpSolver::recordIteration(IterationInfo info) {
  info.merit = merit_;
  info.cost = total_.cost;
  info.max_equality_violation = total_.max_equality_violation;
  info.max_inequality_violation = total_.max_inequality_violation;
  result_.history.push_back(info);
}

void DdpSolver::recordNominal() {
  result_.merit = merit_;
  result_.cost = total_.cost;
  result_.max_equality_violation = total_.max_equality_violation;
  result_.max_inequality_violation = total_.max_inequality_violation;
}

const SolverResult& DdpSolver::iterate(int max_iterations) {
  result_.status = SolverStatus::kNotSolved;
  result_.message.clear();
  result_.iterations = 0;
  result_.history.clear();
  result_.initial_merit = merit_;
  recordNominal();
  result_.policy_valid = false;
  if (!std::isfinite(merit_)) {
    fail(SolverStatus::kNonFinite, "ocp: the rollout of the initial guess from x0 at t = " +
                                       std::to_string(times_(0)) + " s is not finite");
    return result_;
  }
  result_.status = SolverStatus::kMaxIterations;
  double regularization = 0.0;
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
  result_.policy_valid = has_gains_ && X_.allFinite() && U_.allFinite();
  return result_;
}

void DdpSolver::fillPolicy(FeedbackPolicy& policy) const {
  policy.resize(nx_, nu_, N_ + 1);
  policy.times() = times_;
  policy.nominalStates() = X_;
  policy.nominalInputs().leftCols(N_) = U_;
  policy.nominalInputs().col(N_) = U_.col(N_ - 1);
  const Eigen::Index nK = static_cast<Eigen::Index>(nx_) * N_;
  if (has_gains_) {
    policy.gains().leftCols(nK) = K_;
    policy.gains().rightCols(nx_) = K_.rightCols(nx_);
  } else {
    policy.gains().setZero();
  }
}

}  // namespace tether
