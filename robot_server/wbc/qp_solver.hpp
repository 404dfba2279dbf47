#pragma once
// Dense strictly convex QP  min 0.5 z'Hz + g'z  s.t.  A z = b,  C z >= d, solved by the dual
// active-set method of Goldfarb and Idnani (1983), the method of quadprog / eiquadprog: start at
// the unconstrained minimum, add the most violated constraint, drop those whose multiplier would
// turn negative. Every workspace is sized at construction; solve() allocates nothing.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace tether {

struct QpSettings {
  int max_iterations = 200;  // active-set changes (additions and drops of inequalities) per solve
  // An inequality holds when (C_i z - d_i) / |C_i| >= -tolerance; a linearly dependent equality
  // is redundant when |A_i z - b_i| <= tolerance (1 + |b_i| + |A_i|_1 |z|_inf), else infeasible.
  double tolerance = 1e-9;
};

enum class QpStatus {
  kSolved,
  kInfeasible,        // no z satisfies the constraints (or the equalities are inconsistent)
  kMaxIterations,     // settings.max_iterations active-set changes without reaching optimality
  kInvalidInput,      // sizes, capacities, non-finite numbers, H not positive definite
  kNumericalFailure,  // the iterate became non-finite (overflow); z is not written
};

const char* qpStatusName(QpStatus status);

class DenseQpSolver {
 public:
  /// Capacities: every later solve() may use up to these sizes without allocating.
  /// Throws std::invalid_argument for a capacity < 0 (max_variables < 1) or bad settings.
  DenseQpSolver(int max_variables, int max_equalities, int max_inequalities,
                QpSettings settings = {});

  /// H (n x n, only its lower triangle is read) must be positive definite; A is me x n, C is
  /// mi x n (me, mi may be 0, a 0-row matrix may have any number of columns), b and d match them,
  /// z has n entries. z is written only when the result is kSolved; otherwise it is untouched and
  /// lastError() says why.
  QpStatus solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                 const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::MatrixXd>& A,
                 const Eigen::Ref<const Eigen::VectorXd>& b,
                 const Eigen::Ref<const Eigen::MatrixXd>& C,
                 const Eigen::Ref<const Eigen::VectorXd>& d, Eigen::Ref<Eigen::VectorXd> z);

  /// Active-set changes of the last solve (the equalities, added first, are not counted).
  int iterations() const { return iterations_; }
  /// 0.5 z'Hz + g'z at the last solution (NaN after a failed solve).
  double objective() const { return objective_; }
  /// Multipliers of the last solution, equalities then inequalities (me + mi entries), with
  /// H z + g = A' lambda_eq + C' lambda_in, lambda_in >= 0 and 0 for inactive inequalities.
  /// All zero after a failed solve (empty after kInvalidInput).
  Eigen::Ref<const Eigen::VectorXd> multipliers() const {
    return multipliers_.head(num_equalities_ + num_inequalities_);
  }
  /// Constraints in the active set at the last solution: indices into the multipliers
  /// (0 .. me-1 equalities, me .. me+mi-1 inequalities). Redundant equalities are not in it.
  std::span<const int> activeSet() const {
    return std::span<const int>(active_.data(), static_cast<std::size_t>(num_active_));
  }
  int numActive() const { return num_active_; }
  /// Why the last solve did not return kSolved (empty after kSolved).
  const std::string& lastError() const { return error_; }

  int maxVariables() const { return max_variables_; }
  int maxEqualities() const { return max_equalities_; }
  int maxInequalities() const { return max_inequalities_; }
  const QpSettings& settings() const { return settings_; }

 private:
  bool validate(const Eigen::Ref<const Eigen::MatrixXd>& H,
                const Eigen::Ref<const Eigen::VectorXd>& g,
                const Eigen::Ref<const Eigen::MatrixXd>& A,
                const Eigen::Ref<const Eigen::VectorXd>& b,
                const Eigen::Ref<const Eigen::MatrixXd>& C,
                const Eigen::Ref<const Eigen::VectorXd>& d, const Eigen::Ref<Eigen::VectorXd>& z);
  bool factorize(const Eigen::Ref<const Eigen::MatrixXd>& H,
                 const Eigen::Ref<const Eigen::VectorXd>& g);
  /// step_ = J' n_p, then the primal direction z_step_ = J2 J2' n_p and the dual direction
  /// r_ = R^-1 J1' n_p. Returns false when n_p lies in the span of the active normals.
  bool computeStep(int n);
  /// Appends constraint `id` (normal in normal_, step_ already J' n_p) to the active set.
  void addConstraint(int n, int id, double multiplier);
  /// Removes the active constraint at position `position` and retriangularizes R.
  void dropConstraint(int n, int position);
  /// The equalities, each with a full step (multipliers free in sign, never dropped); false when
  /// one is dependent on the previous ones and inconsistent with them.
  bool addEqualities(const Eigen::Ref<const Eigen::MatrixXd>& A,
                     const Eigen::Ref<const Eigen::VectorXd>& b, int n);
  /// The inequality rows' norms; false when a zero row needs 0 >= d_i > tolerance.
  bool checkZeroRows(const Eigen::Ref<const Eigen::MatrixXd>& C,
                     const Eigen::Ref<const Eigen::VectorXd>& d);
  /// The most violated inactive inequality by distance to its hyperplane; -1 when none is.
  int mostViolated(const Eigen::Ref<const Eigen::MatrixXd>& C,
                   const Eigen::Ref<const Eigen::VectorXd>& d, int n);
  /// Makes inequality p active, dropping the active inequalities whose multipliers reach zero on
  /// the way; kSolved once it is, or why it cannot be.
  QpStatus addInequality(const Eigen::Ref<const Eigen::MatrixXd>& C,
                         const Eigen::Ref<const Eigen::VectorXd>& d, int n, int p);
  void fail(const char* format, ...) __attribute__((format(printf, 2, 3)));

  int max_variables_, max_equalities_, max_inequalities_;
  QpSettings settings_;

  Eigen::MatrixXd cholesky_;  // L of H = L L' (lower triangle)
  Eigen::MatrixXd J_;         // L^-T Q: columns q.. span the null space of the active normals
  Eigen::MatrixXd R_;         // upper triangular, J(:, 0:q)' N = R
  Eigen::VectorXd x_, normal_, step_, z_step_, r_, u_, work_;
  Eigen::VectorXd slack_, row_norm_, multipliers_;
  std::vector<int> active_;      // constraint ids in active order
  std::vector<char> is_active_;  // per inequality
  int q_ = 0;                    // active constraints
  int num_equalities_ = 0, num_inequalities_ = 0;
  int num_active_ = 0;
  int iterations_ = 0;
  double objective_ = 0.0;
  std::string error_;
};

}  // namespace tether
