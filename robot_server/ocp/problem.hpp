#pragma once
// An optimal control problem: discrete dynamics plus named cost and constraint terms, each active
// by time. Immutable while a solver uses it; each solver worker's data (the shared data, the
// dynamics' and every term's) lives in its ProblemData.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "robot_server/ocp/constraint.hpp"
#include "robot_server/ocp/cost.hpp"
#include "robot_server/ocp/relaxed_barrier.hpp"
#include "robot_server/ocp/system.hpp"

namespace tether {

/// When a term applies (gait phases, windows). Default: always.
struct Activity {
  std::function<bool(double)> predicate;

  static Activity always() { return {}; }
  /// Active for t in [t_start, t_end).
  static Activity between(double t_start, double t_end);
  bool isActive(double t) const { return !predicate || predicate(t); }
};

enum class EqualityMethod { kProjection, kAugmentedLagrangian };

struct StageCostTerm {
  std::string name;
  std::shared_ptr<const StageCost> term;
  Activity activity;
};

struct TerminalCostTerm {
  std::string name;
  std::shared_ptr<const TerminalCost> term;
};

struct EqualityTerm {
  std::string name;
  std::shared_ptr<const StateInputConstraint> term;
  Activity activity;
  EqualityMethod method = EqualityMethod::kProjection;
  double penalty = 0.0;       // augmented Lagrangian rho
  int multiplier_offset = 0;  // row of its multipliers (augmented Lagrangian only)
};

struct InequalityTerm {
  std::string name;
  std::shared_ptr<const StateInputConstraint> term;
  RelaxedBarrier barrier;
  Activity activity;
};

class OptimalControlProblem {
 public:
  explicit OptimalControlProblem(std::shared_ptr<const DiscreteSystem> dynamics);

  /// Running cost l(x, u, t); the solver integrates it as l dt.
  OptimalControlProblem& addStageCost(std::string name, std::shared_ptr<const StageCost> term,
                                      Activity activity = {});
  OptimalControlProblem& addTerminalCost(std::string name,
                                         std::shared_ptr<const TerminalCost> term);
  /// g(x, u, t) = 0 eliminated by projection: dg/du must have full row rank wherever it is active.
  OptimalControlProblem& addProjectedEquality(std::string name,
                                              std::shared_ptr<const StateInputConstraint> term,
                                              Activity activity = {});
  /// g(x, u, t) = 0 by augmented Lagrangian dt (lambda' g + rho/2 |g|^2), lambda += rho g per
  /// iteration. Works for state-only constraints too.
  OptimalControlProblem& addAugmentedLagrangianEquality(
      std::string name, std::shared_ptr<const StateInputConstraint> term, double penalty,
      Activity activity = {});
  /// h(x, u, t) >= 0 softened by the relaxed barrier, integrated as B(h) dt.
  OptimalControlProblem& addInequality(std::string name,
                                       std::shared_ptr<const StateInputConstraint> term,
                                       RelaxedBarrier barrier, Activity activity = {});

  const DiscreteSystem& dynamics() const { return *dynamics_; }
  int stateDim() const { return nx_; }
  int inputDim() const { return nu_; }
  const std::vector<StageCostTerm>& stageCosts() const { return stage_costs_; }
  const std::vector<TerminalCostTerm>& terminalCosts() const { return terminal_costs_; }
  const std::vector<EqualityTerm>& equalities() const { return equalities_; }
  const std::vector<InequalityTerm>& inequalities() const { return inequalities_; }
  /// Rows of all projected equalities stacked (the most that can be active at once).
  int projectedRows() const { return projected_rows_; }
  /// Augmented Lagrangian multipliers per node.
  int multiplierRows() const { return multiplier_rows_; }
  /// Largest dimension of any constraint term.
  int maxConstraintDim() const { return max_constraint_dim_; }
  /// Names of the projected equalities active at t, comma separated (for error messages).
  std::string activeProjectedNames(double t) const;

  /// What makes each worker's shared data (e.g. a robot's kinematics workspace); none by default.
  using SharedDataFactory = std::function<std::unique_ptr<SharedData>()>;
  OptimalControlProblem& setSharedDataFactory(SharedDataFactory factory);
  /// A new shared data object (null without a factory).
  std::unique_ptr<SharedData> createSharedData() const;

  /// What a solver's caller runs before each solve, on its thread, before any term is evaluated
  /// (e.g. taking the newest walk plan the terms then read); nothing by default.
  using PreSolve = std::function<void()>;
  OptimalControlProblem& setPreSolve(PreSolve pre_solve);
  void preSolve() const {
    if (pre_solve_) pre_solve_();
  }

 private:
  void requireNewName(const std::string& name, const char* kind) const;
  void requireDims(const std::string& name, const StateInputConstraint& term);

  std::shared_ptr<const DiscreteSystem> dynamics_;
  int nx_ = 0;
  int nu_ = 0;
  std::vector<StageCostTerm> stage_costs_;
  std::vector<TerminalCostTerm> terminal_costs_;
  std::vector<EqualityTerm> equalities_;
  std::vector<InequalityTerm> inequalities_;
  int projected_rows_ = 0;
  int multiplier_rows_ = 0;
  int max_constraint_dim_ = 0;
  SharedDataFactory shared_data_factory_;
  PreSolve pre_solve_;
};

/// One solver worker's data of a problem: the shared data, the dynamics' data, one data object per
/// term (in the problem's order, all made from that shared data) and constraint scratch. All of it
/// is sized here; evaluations allocate nothing.
struct ProblemData {
  explicit ProblemData(const OptimalControlProblem& problem);

  std::unique_ptr<SharedData> shared;  // the problem's factory's (null without one)
  std::unique_ptr<SystemData> system;
  std::vector<std::unique_ptr<TermData>> stage_costs;     // per problem.stageCosts()
  std::vector<std::unique_ptr<TermData>> terminal_costs;  // per problem.terminalCosts()
  std::vector<std::unique_ptr<TermData>> equalities;      // per problem.equalities()
  std::vector<std::unique_ptr<TermData>> inequalities;    // per problem.inequalities()
  Vector x_next;  // nx: dynamics output when only the Jacobians are wanted
  Vector g;       // max constraint dim: constraint value
  Matrix g_x;     // max dim x nx: constraint Jacobians
  Matrix g_u;     // max dim x nu
  Vector w;       // max dim: per-row second-derivative weights
  Vector w1;      // max dim: per-row first-derivative weights
  Matrix w_g_x;   // max dim x nx: weighted Jacobian rows
  Matrix w_g_u;   // max dim x nu
};

/// The pieces of a stage's (or the terminal node's) contribution to the merit.
struct StageValue {
  double cost = 0.0;                      // dt-weighted stage costs (or the terminal cost)
  double barrier = 0.0;                   // dt-weighted relaxed barriers
  double lagrangian = 0.0;                // dt-weighted augmented Lagrangian terms
  double projected_sq = 0.0;              // dt-weighted squared norm of the projected equalities
  double max_equality_violation = 0.0;    // max |g| of equalities
  double max_inequality_violation = 0.0;  // max(-h, 0) of inequalities (the barrier allows some)

  void accumulate(const StageValue& other);
};

/// The linear-quadratic model of one node: x_next ~ A dx + B du, cost model (costs, barriers and
/// augmented Lagrangian terms), and the stacked projected equalities C dx + D du + e = 0.
struct LqNode {
  LqNode(int nx, int nu, int projected_rows);

  Matrix A;
  Matrix B;
  QuadraticModel cost;
  int num_projected = 0;  // active rows of C, D, e
  Matrix C;
  Matrix D;
  Vector e;
};

/// x_next and the value of stage (t, dt, x, u).
void evaluateStage(const OptimalControlProblem& problem, ProblemData& data, double t, double dt,
                   ConstVectorRef x, ConstVectorRef u, ConstVectorRef multipliers, VectorRef x_next,
                   StageValue& value);
/// The terminal cost at (t, x).
void evaluateTerminal(const OptimalControlProblem& problem, ProblemData& data, double t,
                      ConstVectorRef x, StageValue& value);
/// The LQ model of stage (t, dt, x, u).
void approximateStage(const OptimalControlProblem& problem, ProblemData& data, double t, double dt,
                      ConstVectorRef x, ConstVectorRef u, ConstVectorRef multipliers, LqNode& node);
/// The quadratic model of the terminal cost (node.cost.dx, dxx, value).
void approximateTerminal(const OptimalControlProblem& problem, ProblemData& data, double t,
                         ConstVectorRef x, LqNode& node);
/// Augmented Lagrangian update lambda += rho g for the active terms (inactive ones reset to 0).
void updateMultipliers(const OptimalControlProblem& problem, ProblemData& data, double t,
                       ConstVectorRef x, ConstVectorRef u, VectorRef multipliers);

}  // namespace tether
