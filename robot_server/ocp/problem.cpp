#include "robot_server/ocp/problem.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace tether {

Activity Activity::between(double t_start, double t_end) {
  return Activity{[t_start, t_end](double t) {
    return t >= t_start && t < t_end;
  }};
}

OptimalControlProblem::OptimalControlProblem(std::shared_ptr<const DiscreteSystem> dynamics)
    : dynamics_(std::move(dynamics)) {
  if (!dynamics_) throw std::invalid_argument("ocp: OptimalControlProblem needs dynamics");
  nx_ = dynamics_->stateDim();
  nu_ = dynamics_->inputDim();
  if (nx_ <= 0 || nu_ <= 0) {
    throw std::invalid_argument("ocp: dynamics must have nx > 0 and nu > 0 (got nx = " +
                                std::to_string(nx_) + ", nu = " + std::to_string(nu_) + ")");
  }
}

void OptimalControlProblem::requireNewName(const std::string& name, const char* kind) const {
  if (name.empty()) throw std::invalid_argument(std::string("ocp: a ") + kind + " needs a name");
  auto same = [&name](const auto& entry) {
    return entry.name == name;
  };
  if (std::any_of(stage_costs_.begin(), stage_costs_.end(), same) ||
      std::any_of(terminal_costs_.begin(), terminal_costs_.end(), same) ||
      std::any_of(equalities_.begin(), equalities_.end(), same) ||
      std::any_of(inequalities_.begin(), inequalities_.end(), same)) {
    throw std::invalid_argument("ocp: the problem already has a term named '" + name + "'");
  }
}

void OptimalControlProblem::requireDims(const std::string& name, const StateInputConstraint& term) {
  if (term.dim() <= 0) {
    throw std::invalid_argument("ocp: constraint '" + name + "' must have dim() > 0 (got " +
                                std::to_string(term.dim()) + ")");
  }
  max_constraint_dim_ = std::max(max_constraint_dim_, term.dim());
}

OptimalControlProblem& OptimalControlProblem::addStageCost(std::string name,
                                                           std::shared_ptr<const StageCost> term,
                                                           Activity activity) {
  requireNewName(name, "stage cost");
  if (!term) throw std::invalid_argument("ocp: stage cost '" + name + "' is null");
  stage_costs_.push_back({std::move(name), std::move(term), std::move(activity)});
  return *this;
}

OptimalControlProblem& OptimalControlProblem::addTerminalCost(
    std::string name, std::shared_ptr<const TerminalCost> term) {
  requireNewName(name, "terminal cost");
  if (!term) throw std::invalid_argument("ocp: terminal cost '" + name + "' is null");
  terminal_costs_.push_back({std::move(name), std::move(term)});
  return *this;
}

OptimalControlProblem& OptimalControlProblem::addProjectedEquality(
    std::string name, std::shared_ptr<const StateInputConstraint> term, Activity activity) {
  requireNewName(name, "constraint");
  if (!term) throw std::invalid_argument("ocp: constraint '" + name + "' is null");
  requireDims(name, *term);
  if (term->dim() > nu_) {
    throw std::invalid_argument("ocp: projected equality '" + name + "' has " +
                                std::to_string(term->dim()) + " rows but there are only " +
                                std::to_string(nu_) +
                                " inputs; projection needs an input Jacobian of full row rank");
  }
  projected_rows_ += term->dim();
  equalities_.push_back(
      {std::move(name), std::move(term), std::move(activity), EqualityMethod::kProjection, 0.0, 0});
  return *this;
}

OptimalControlProblem& OptimalControlProblem::addAugmentedLagrangianEquality(
    std::string name, std::shared_ptr<const StateInputConstraint> term, double penalty,
    Activity activity) {
  requireNewName(name, "constraint");
  if (!term) throw std::invalid_argument("ocp: constraint '" + name + "' is null");
  if (!(penalty > 0.0)) {
    throw std::invalid_argument("ocp: augmented Lagrangian equality '" + name +
                                "': penalty must be > 0 (got " + std::to_string(penalty) + ")");
  }
  requireDims(name, *term);
  const int offset = multiplier_rows_;
  multiplier_rows_ += term->dim();
  equalities_.push_back({std::move(name), std::move(term), std::move(activity),
                         EqualityMethod::kAugmentedLagrangian, penalty, offset});
  return *this;
}

OptimalControlProblem& OptimalControlProblem::addInequality(
    std::string name, std::shared_ptr<const StateInputConstraint> term, RelaxedBarrier barrier,
    Activity activity) {
  requireNewName(name, "constraint");
  if (!term) throw std::invalid_argument("ocp: constraint '" + name + "' is null");
  if (!(barrier.mu > 0.0) || !(barrier.delta > 0.0)) {
    throw std::invalid_argument(
        "ocp: inequality '" + name + "': relaxed barrier needs mu > 0 and delta > 0 (got mu = " +
        std::to_string(barrier.mu) + ", delta = " + std::to_string(barrier.delta) + ")");
  }
  requireDims(name, *term);
  inequalities_.push_back({std::move(name), std::move(term), barrier, std::move(activity)});
  return *this;
}

std::string OptimalControlProblem::activeProjectedNames(double t) const {
  std::string names;
  for (const EqualityTerm& eq : equalities_) {
    if (eq.method != EqualityMethod::kProjection || !eq.activity.isActive(t)) continue;
    if (!names.empty()) names += ", ";
    names += "'" + eq.name + "'";
  }
  return names;
}

OptimalControlProblem& OptimalControlProblem::setSharedDataFactory(SharedDataFactory factory) {
  shared_data_factory_ = std::move(factory);
  return *this;
}

OptimalControlProblem& OptimalControlProblem::setPreSolve(PreSolve pre_solve) {
  pre_solve_ = std::move(pre_solve);
  return *this;
}

std::unique_ptr<SharedData> OptimalControlProblem::createSharedData() const {
  return shared_data_factory_ ? shared_data_factory_() : nullptr;
}

namespace {

template <typename Terms>
std::vector<std::unique_ptr<TermData>> createTermData(const Terms& terms, SharedData* shared) {
  std::vector<std::unique_ptr<TermData>> data;
  data.reserve(terms.size());
  for (const auto& entry : terms) data.push_back(entry.term->createData(shared));
  return data;
}

}  // namespace

ProblemData::ProblemData(const OptimalControlProblem& problem)
    : shared(problem.createSharedData()),
      system(problem.dynamics().createData(shared.get())),
      stage_costs(createTermData(problem.stageCosts(), shared.get())),
      terminal_costs(createTermData(problem.terminalCosts(), shared.get())),
      equalities(createTermData(problem.equalities(), shared.get())),
      inequalities(createTermData(problem.inequalities(), shared.get())),
      x_next(problem.stateDim()),
      g(problem.maxConstraintDim()),
      g_x(problem.maxConstraintDim(), problem.stateDim()),
      g_u(problem.maxConstraintDim(), problem.inputDim()),
      w(problem.maxConstraintDim()),
      w1(problem.maxConstraintDim()),
      w_g_x(problem.maxConstraintDim(), problem.stateDim()),
      w_g_u(problem.maxConstraintDim(), problem.inputDim()) {}

void StageValue::accumulate(const StageValue& other) {
  cost += other.cost;
  barrier += other.barrier;
  lagrangian += other.lagrangian;
  projected_sq += other.projected_sq;
  max_equality_violation = std::max(max_equality_violation, other.max_equality_violation);
  max_inequality_violation = std::max(max_inequality_violation, other.max_inequality_violation);
}

LqNode::LqNode(int nx, int nu, int projected_rows)
    : A(nx, nx),
      B(nx, nu),
      cost(nx, nu),
      C(projected_rows, nx),
      D(projected_rows, nu),
      e(projected_rows) {
  A.setZero();
  B.setZero();
  C.setZero();
  D.setZero();
  e.setZero();
}

namespace {

/// The value parts of every constraint term at (t, x, u); g rows in data.g.
void evaluateConstraints(const OptimalControlProblem& problem, ProblemData& data, double t,
                         double dt, ConstVectorRef x, ConstVectorRef u, ConstVectorRef multipliers,
                         StageValue& value) {
  for (std::size_t i = 0; i < problem.equalities().size(); ++i) {
    const EqualityTerm& eq = problem.equalities()[i];
    if (!eq.activity.isActive(t)) continue;
    const int m = eq.term->dim();
    auto g = data.g.head(m);
    eq.term->value(t, x, u, *data.equalities[i], g);
    value.max_equality_violation = std::max(value.max_equality_violation, g.cwiseAbs().maxCoeff());
    if (eq.method == EqualityMethod::kProjection) {
      value.projected_sq += dt * g.squaredNorm();
    } else {
      value.lagrangian += dt * (multipliers.segment(eq.multiplier_offset, m).dot(g) +
                                0.5 * eq.penalty * g.squaredNorm());
    }
  }
  for (std::size_t i = 0; i < problem.inequalities().size(); ++i) {
    const InequalityTerm& in = problem.inequalities()[i];
    if (!in.activity.isActive(t)) continue;
    const int m = in.term->dim();
    auto h = data.g.head(m);
    in.term->value(t, x, u, *data.inequalities[i], h);
    for (int r = 0; r < m; ++r) {
      value.barrier += dt * in.barrier.value(h(r));
      value.max_inequality_violation = std::max(value.max_inequality_violation, -h(r));
    }
  }
}

/// cost += scale * (g' W g / 2 + w1' g) in Gauss-Newton form, with W = diag(w2) and w1 given.
/// data.g, data.g_x, data.g_u hold the term's m rows; data.w holds w2.
void addGaussNewtonPenalty(ProblemData& data, int m, double scale, ConstVectorRef w1,
                           QuadraticModel& cost) {
  auto g_x = data.g_x.topRows(m);
  auto g_u = data.g_u.topRows(m);
  auto w_g_x = data.w_g_x.topRows(m);
  auto w_g_u = data.w_g_u.topRows(m);
  cost.dx.noalias() += scale * (g_x.transpose() * w1);
  cost.du.noalias() += scale * (g_u.transpose() * w1);
  w_g_x = data.w.head(m).asDiagonal() * g_x;
  w_g_u = data.w.head(m).asDiagonal() * g_u;
  cost.dxx.noalias() += scale * (g_x.transpose() * w_g_x);
  cost.duu.noalias() += scale * (g_u.transpose() * w_g_u);
  cost.dux.noalias() += scale * (g_u.transpose() * w_g_x);
}

}  // namespace

void evaluateStage(const OptimalControlProblem& problem, ProblemData& data, double t, double dt,
                   ConstVectorRef x, ConstVectorRef u, ConstVectorRef multipliers, VectorRef x_next,
                   StageValue& value) {
  value = StageValue{};
  problem.dynamics().step(t, dt, x, u, data.system.get(), x_next);
  for (std::size_t i = 0; i < problem.stageCosts().size(); ++i) {
    const StageCostTerm& c = problem.stageCosts()[i];
    if (c.activity.isActive(t)) value.cost += dt * c.term->value(t, x, u, *data.stage_costs[i]);
  }
  evaluateConstraints(problem, data, t, dt, x, u, multipliers, value);
}

void evaluateTerminal(const OptimalControlProblem& problem, ProblemData& data, double t,
                      ConstVectorRef x, StageValue& value) {
  value = StageValue{};
  for (std::size_t i = 0; i < problem.terminalCosts().size(); ++i) {
    value.cost += problem.terminalCosts()[i].term->value(t, x, *data.terminal_costs[i]);
  }
}

void approximateStage(const OptimalControlProblem& problem, ProblemData& data, double t, double dt,
                      ConstVectorRef x, ConstVectorRef u, ConstVectorRef multipliers,
                      LqNode& node) {
  QuadraticModel& cost = node.cost;
  cost.setZero();
  // The nominal x_next is already known from the rollout; linearize() writes it to scratch.
  problem.dynamics().linearize(t, dt, x, u, data.system.get(), data.x_next, node.A, node.B);
  for (std::size_t i = 0; i < problem.stageCosts().size(); ++i) {
    const StageCostTerm& c = problem.stageCosts()[i];
    if (c.activity.isActive(t)) {
      c.term->addQuadraticApproximation(t, x, u, dt, *data.stage_costs[i], cost);
    }
  }
  node.num_projected = 0;
  for (std::size_t i = 0; i < problem.equalities().size(); ++i) {
    const EqualityTerm& eq = problem.equalities()[i];
    if (!eq.activity.isActive(t)) continue;
    const int m = eq.term->dim();
    TermData& term_data = *data.equalities[i];
    if (eq.method == EqualityMethod::kProjection) {
      const int row = node.num_projected;
      eq.term->linearApproximation(t, x, u, term_data, node.e.segment(row, m),
                                   node.C.middleRows(row, m), node.D.middleRows(row, m));
      node.num_projected += m;
      continue;
    }
    auto g = data.g.head(m);
    eq.term->linearApproximation(t, x, u, term_data, g, data.g_x.topRows(m), data.g_u.topRows(m));
    auto lambda = multipliers.segment(eq.multiplier_offset, m);
    cost.value += dt * (lambda.dot(g) + 0.5 * eq.penalty * g.squaredNorm());
    data.w1.head(m) = lambda + eq.penalty * g;
    data.w.head(m).setConstant(eq.penalty);
    addGaussNewtonPenalty(data, m, dt, data.w1.head(m), cost);
  }
  for (std::size_t i = 0; i < problem.inequalities().size(); ++i) {
    const InequalityTerm& in = problem.inequalities()[i];
    if (!in.activity.isActive(t)) continue;
    const int m = in.term->dim();
    auto h = data.g.head(m);
    in.term->linearApproximation(t, x, u, *data.inequalities[i], h, data.g_x.topRows(m),
                                 data.g_u.topRows(m));
    for (int r = 0; r < m; ++r) {
      cost.value += dt * in.barrier.value(h(r));
      data.w1(r) = in.barrier.derivative(h(r));
      data.w(r) = in.barrier.secondDerivative(h(r));
    }
    addGaussNewtonPenalty(data, m, dt, data.w1.head(m), cost);
  }
}

void approximateTerminal(const OptimalControlProblem& problem, ProblemData& data, double t,
                         ConstVectorRef x, LqNode& node) {
  node.cost.setZero();
  node.num_projected = 0;
  for (std::size_t i = 0; i < problem.terminalCosts().size(); ++i) {
    problem.terminalCosts()[i].term->addQuadraticApproximation(t, x, 1.0, *data.terminal_costs[i],
                                                               node.cost);
  }
}

void updateMultipliers(const OptimalControlProblem& problem, ProblemData& data, double t,
                       ConstVectorRef x, ConstVectorRef u, VectorRef multipliers) {
  for (std::size_t i = 0; i < problem.equalities().size(); ++i) {
    const EqualityTerm& eq = problem.equalities()[i];
    if (eq.method != EqualityMethod::kAugmentedLagrangian) continue;
    const int m = eq.term->dim();
    auto lambda = multipliers.segment(eq.multiplier_offset, m);
    if (!eq.activity.isActive(t)) {
      lambda.setZero();
      continue;
    }
    auto g = data.g.head(m);
    eq.term->value(t, x, u, *data.equalities[i], g);
    lambda += eq.penalty * g;
  }
}

}  // namespace tether
