#include "robot_server/wbc/qp_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace tether {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// n_p counts as linearly dependent on the active normals when the part of J' n_p outside them
// is below this fraction of |J' n_p| (the sine of the angle in the H^-1 metric).
constexpr double kLinearDependence = 1e-10;
constexpr std::size_t kErrorCapacity = 320;

/// (u, v) <- (c u + s v, -s u + c v) on n entries: a Givens rotation of two columns of J.
void rotateColumns(double* __restrict u, double* __restrict v, int n, double c, double s) {
  for (int k = 0; k < n; ++k) {
    const double t1 = u[k], t2 = v[k];
    u[k] = c * t1 + s * t2;
    v[k] = -s * t1 + c * t2;
  }
}

}  // namespace

const char* qpStatusName(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kInvalidInput:
      return "invalid_input";
    case QpStatus::kNumericalFailure:
      return "numerical_failure";
  }
  return "unknown";
}

DenseQpSolver::DenseQpSolver(int max_variables, int max_equalities, int max_inequalities,
                             QpSettings settings)
    : max_variables_(max_variables),
      max_equalities_(max_equalities),
      max_inequalities_(max_inequalities),
      settings_(settings) {
  if (max_variables < 1 || max_equalities < 0 || max_inequalities < 0) {
    throw std::invalid_argument(
        "DenseQpSolver: capacities must be max_variables >= 1, max_equalities >= 0, "
        "max_inequalities >= 0 (got " +
        std::to_string(max_variables) + ", " + std::to_string(max_equalities) + ", " +
        std::to_string(max_inequalities) + ")");
  }
  if (settings.max_iterations < 1) {
    throw std::invalid_argument("DenseQpSolver: settings.max_iterations must be >= 1 (got " +
                                std::to_string(settings.max_iterations) + ")");
  }
  if (!(settings.tolerance > 0.0) || !std::isfinite(settings.tolerance)) {
    throw std::invalid_argument("DenseQpSolver: settings.tolerance must be finite and > 0 (got " +
                                std::to_string(settings.tolerance) + ")");
  }
  const int n = max_variables;
  cholesky_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  x_.setZero(n);
  normal_.setZero(n);
  step_.setZero(n);
  z_step_.setZero(n);
  r_.setZero(n);
  u_.setZero(n);
  work_.setZero(n);
  slack_.setZero(max_inequalities);
  row_norm_.setZero(max_inequalities);
  multipliers_.setZero(max_equalities + max_inequalities);
  active_.assign(static_cast<std::size_t>(n), -1);
  is_active_.assign(static_cast<std::size_t>(max_inequalities), 0);
  error_.reserve(kErrorCapacity);
}

void DenseQpSolver::fail(const char* format, ...) {
  char buffer[kErrorCapacity];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  error_.assign(buffer);  // within the reserved capacity: no allocation
}

bool DenseQpSolver::validate(const Eigen::Ref<const Eigen::MatrixXd>& H,
                             const Eigen::Ref<const Eigen::VectorXd>& g,
                             const Eigen::Ref<const Eigen::MatrixXd>& A,
                             const Eigen::Ref<const Eigen::VectorXd>& b,
                             const Eigen::Ref<const Eigen::MatrixXd>& C,
                             const Eigen::Ref<const Eigen::VectorXd>& d,
                             const Eigen::Ref<Eigen::VectorXd>& z) {
  const long n = H.rows(), me = A.rows(), mi = C.rows();
  if (n < 1 || H.cols() != n) {
    fail("DenseQpSolver: H must be square with n >= 1 (got %ld x %ld)", H.rows(), H.cols());
    return false;
  }
  if (n > max_variables_ || me > max_equalities_ || mi > max_inequalities_) {
    fail("DenseQpSolver: sizes n = %ld, me = %ld, mi = %ld exceed the capacities %d, %d, %d", n, me,
         mi, max_variables_, max_equalities_, max_inequalities_);
    return false;
  }
  if (g.size() != n || z.size() != n) {
    fail("DenseQpSolver: g and z must have n = %ld entries (got %ld and %ld)", n, g.size(),
         z.size());
    return false;
  }
  if ((me > 0 && A.cols() != n) || b.size() != me) {
    fail("DenseQpSolver: A must be me x n = %ld x %ld and b have me entries (got %ld x %ld, %ld)",
         me, n, A.rows(), A.cols(), b.size());
    return false;
  }
  if ((mi > 0 && C.cols() != n) || d.size() != mi) {
    fail("DenseQpSolver: C must be mi x n = %ld x %ld and d have mi entries (got %ld x %ld, %ld)",
         mi, n, C.rows(), C.cols(), d.size());
    return false;
  }
  if (!H.allFinite() || !g.allFinite()) {
    fail("DenseQpSolver: H or g holds a non-finite number");
    return false;
  }
  if ((me > 0 && !A.allFinite()) || !b.allFinite()) {
    fail("DenseQpSolver: A or b holds a non-finite number");
    return false;
  }
  if ((mi > 0 && !C.allFinite()) || !d.allFinite()) {
    fail("DenseQpSolver: C or d holds a non-finite number");
    return false;
  }
  return true;
}

bool DenseQpSolver::factorize(const Eigen::Ref<const Eigen::MatrixXd>& H,
                              const Eigen::Ref<const Eigen::VectorXd>& g) {
  const int n = static_cast<int>(H.rows());
  Eigen::Ref<Eigen::MatrixXd> L = cholesky_.topLeftCorner(n, n);
  L.triangularView<Eigen::Lower>() = H.triangularView<Eigen::Lower>();
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(L);  // in place
  if (llt.info() != Eigen::Success) {
    fail("DenseQpSolver: H (%d x %d) is not positive definite (Cholesky failed)", n, n);
    return false;
  }
  // J = L^-T (no active constraint yet, R empty).
  auto J = J_.topLeftCorner(n, n);
  J.setIdentity();
  llt.matrixU().solveInPlace(J);
  // Unconstrained minimum x = -H^-1 g = -J J' g.
  work_.head(n).noalias() = J.transpose() * g;
  x_.head(n).noalias() = -J * work_.head(n);
  return true;
}

bool DenseQpSolver::computeStep(int n) {
  const int q = q_;
  const auto J = J_.topLeftCorner(n, n);
  step_.head(n).noalias() = J.transpose() * normal_.head(n);
  const double full_norm = step_.head(n).norm();
  const double null_norm = step_.segment(q, n - q).norm();
  if (q > 0) {
    auto r = r_.head(q);
    r = step_.head(q);
    R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r);
  }
  if (!(null_norm > kLinearDependence * full_norm)) {
    z_step_.head(n).setZero();
    return false;
  }
  z_step_.head(n).noalias() = J.rightCols(n - q) * step_.segment(q, n - q);
  return true;
}

void DenseQpSolver::addConstraint(int n, int id, double multiplier) {
  const int q = q_;
  // Givens rotations from the bottom zero step_(q+1 ..), applied to the columns of J alike.
  for (int j = n - 1; j > q; --j) {
    const double a = step_(j - 1), b = step_(j);
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
    step_(j - 1) = h;
    step_(j) = 0.0;
    rotateColumns(J_.col(j - 1).data(), J_.col(j).data(), n, c, s);
  }
  R_.col(q).head(q + 1) = step_.head(q + 1);
  u_(q) = multiplier;
  active_[static_cast<std::size_t>(q)] = id;
  ++q_;
}

void DenseQpSolver::dropConstraint(int n, int position) {
  const int q = q_;
  for (int k = position; k + 1 < q; ++k) {
    R_.col(k).head(k + 2) = R_.col(k + 1).head(k + 2);
    u_(k) = u_(k + 1);
    active_[static_cast<std::size_t>(k)] = active_[static_cast<std::size_t>(k + 1)];
  }
  // R is now upper Hessenberg from column `position`: rotate rows j, j+1 (and columns of J).
  for (int j = position; j + 1 < q; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b == 0.0) continue;
    const double h = std::sqrt(a * a + b * b), c = a / h, s = b / h;
    R_(j, j) = h;
    R_(j + 1, j) = 0.0;
    for (int k = j + 1; k + 1 < q; ++k) {
      const double t1 = R_(j, k), t2 = R_(j + 1, k);
      R_(j, k) = c * t1 + s * t2;
      R_(j + 1, k) = -s * t1 + c * t2;
    }
    rotateColumns(J_.col(j).data(), J_.col(j + 1).data(), n, c, s);
  }
  R_.col(q - 1).head(q).setZero();
  --q_;
}

QpStatus DenseQpSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                              const Eigen::Ref<const Eigen::VectorXd>& g,
                              const Eigen::Ref<const Eigen::MatrixXd>& A,
                              const Eigen::Ref<const Eigen::VectorXd>& b,
                              const Eigen::Ref<const Eigen::MatrixXd>& C,
                              const Eigen::Ref<const Eigen::VectorXd>& d,
                              Eigen::Ref<Eigen::VectorXd> z) {
  iterations_ = 0;
  num_active_ = 0;
  num_equalities_ = 0;
  num_inequalities_ = 0;
  q_ = 0;
  objective_ = std::numeric_limits<double>::quiet_NaN();
  error_.clear();
  if (!validate(H, g, A, b, C, d, z)) return QpStatus::kInvalidInput;
  const int n = static_cast<int>(H.rows());
  num_equalities_ = static_cast<int>(A.rows());
  num_inequalities_ = static_cast<int>(C.rows());
  multipliers_.head(num_equalities_ + num_inequalities_).setZero();  // stays zero unless solved
  if (!factorize(H, g)) return QpStatus::kInvalidInput;
  if (!addEqualities(A, b, n) || !checkZeroRows(C, d)) return QpStatus::kInfeasible;
  for (;;) {
    const int p = mostViolated(C, d, n);
    if (p < 0) break;  // primal feasible: optimal
    const QpStatus status = addInequality(C, d, n, p);
    if (status != QpStatus::kSolved) return status;
  }
  if (!x_.head(n).allFinite()) {
    fail("DenseQpSolver: the iterate became non-finite (badly scaled problem?)");
    return QpStatus::kNumericalFailure;
  }
  z = x_.head(n);
  work_.head(n).noalias() = H.selfadjointView<Eigen::Lower>() * x_.head(n);
  objective_ = 0.5 * x_.head(n).dot(work_.head(n)) + g.dot(x_.head(n));
  for (int k = 0; k < q_; ++k) multipliers_(active_[static_cast<std::size_t>(k)]) = u_(k);
  num_active_ = q_;
  return QpStatus::kSolved;
}

bool DenseQpSolver::addEqualities(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                  const Eigen::Ref<const Eigen::VectorXd>& b, int n) {
  const double tol = settings_.tolerance;
  for (int i = 0; i < static_cast<int>(A.rows()); ++i) {
    normal_.head(n) = A.row(i).transpose();
    const double violation = normal_.head(n).dot(x_.head(n)) - b(i);
    if (!computeStep(n)) {
      const double scale =
          1.0 + std::abs(b(i)) + normal_.head(n).lpNorm<1>() * x_.head(n).lpNorm<Eigen::Infinity>();
      if (std::abs(violation) <= tol * scale) continue;  // redundant: multiplier 0
      fail(
          "DenseQpSolver: equality %d is linearly dependent on the previous ones and "
          "inconsistent with them (residual %.3g)",
          i, violation);
      return false;
    }
    const double t = -violation / z_step_.head(n).dot(normal_.head(n));
    x_.head(n) += t * z_step_.head(n);
    u_.head(q_) -= t * r_.head(q_);
    addConstraint(n, i, t);
  }
  return true;
}

bool DenseQpSolver::checkZeroRows(const Eigen::Ref<const Eigen::MatrixXd>& C,
                                  const Eigen::Ref<const Eigen::VectorXd>& d) {
  for (int i = 0; i < static_cast<int>(C.rows()); ++i) {
    row_norm_(i) = C.row(i).norm();
    is_active_[static_cast<std::size_t>(i)] = 0;
    if (row_norm_(i) == 0.0 && d(i) > settings_.tolerance) {
      fail("DenseQpSolver: inequality %d has a zero row and needs 0 >= %.6g", i, d(i));
      return false;
    }
  }
  return true;
}

int DenseQpSolver::mostViolated(const Eigen::Ref<const Eigen::MatrixXd>& C,
                                const Eigen::Ref<const Eigen::VectorXd>& d, int n) {
  const int mi = static_cast<int>(C.rows());
  int p = -1;
  double worst = -settings_.tolerance;
  if (mi > 0) {
    slack_.head(mi).noalias() = C * x_.head(n);
    slack_.head(mi) -= d;
  }
  for (int i = 0; i < mi; ++i) {
    if (is_active_[static_cast<std::size_t>(i)] || row_norm_(i) == 0.0) continue;
    const double distance = slack_(i) / row_norm_(i);
    if (distance < worst) {
      worst = distance;
      p = i;
    }
  }
  return p;
}

QpStatus DenseQpSolver::addInequality(const Eigen::Ref<const Eigen::MatrixXd>& C,
                                      const Eigen::Ref<const Eigen::VectorXd>& d, int n, int p) {
  const int me = num_equalities_;
  normal_.head(n) = C.row(p).transpose();
  double u_p = 0.0;
  for (;;) {
    if (iterations_ >= settings_.max_iterations) {
      fail("DenseQpSolver: no optimum after %d active-set changes (settings.max_iterations)",
           iterations_);
      return QpStatus::kMaxIterations;
    }
    const bool primal_step = computeStep(n);
    // Dual step length: the first active inequality whose multiplier reaches zero.
    double t_dual = kInfinity;
    int blocking = -1;
    for (int k = 0; k < q_; ++k) {
      if (active_[static_cast<std::size_t>(k)] < me || !(r_(k) > 0.0)) continue;
      const double ratio = u_(k) / r_(k);
      if (ratio < t_dual) {
        t_dual = ratio;
        blocking = k;
      }
    }
    // Primal step length: constraint p becomes satisfied.
    double t_primal = kInfinity;
    if (primal_step) {
      const double violation = normal_.head(n).dot(x_.head(n)) - d(p);
      t_primal = std::max(0.0, -violation / z_step_.head(n).dot(normal_.head(n)));
    }
    if (blocking < 0 && !primal_step) {
      fail(
          "DenseQpSolver: infeasible, inequality %d cannot be satisfied together with the "
          "active constraints",
          p);
      return QpStatus::kInfeasible;
    }
    const double t = std::min(t_dual, t_primal);
    if (primal_step) x_.head(n) += t * z_step_.head(n);
    u_.head(q_) -= t * r_.head(q_);
    for (int k = 0; k < q_; ++k) {
      if (active_[static_cast<std::size_t>(k)] >= me) u_(k) = std::max(0.0, u_(k));
    }
    u_p += t;
    ++iterations_;
    if (primal_step && t_primal <= t_dual) {
      addConstraint(n, me + p, u_p);
      is_active_[static_cast<std::size_t>(p)] = 1;
      return QpStatus::kSolved;
    }
    is_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(blocking)] - me)] = 0;
    dropConstraint(n, blocking);
  }
}

}  // namespace tether
