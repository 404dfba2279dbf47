#include "robot_server/mpc/real_time_iteration.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace tether {

void MpcSettings::validate() const {
  solver.validate();
  if (iterations_per_call < 1) {
    throw std::invalid_argument("mpc: settings: iterations_per_call must be >= 1 (got " +
                                std::to_string(iterations_per_call) + ")");
  }
  if (cold_start_iterations < 1) {
    throw std::invalid_argument("mpc: settings: cold_start_iterations must be >= 1 (got " +
                                std::to_string(cold_start_iterations) + ")");
  }
  if (!(restart_regularization >= 0.0)) {
    throw std::invalid_argument("mpc: settings: restart_regularization must be >= 0 (got " +
                                std::to_string(restart_regularization) + ")");
  }
  if (emulated_latency < 0) {
    throw std::invalid_argument("mpc: settings: emulated_latency must be >= 0 ns (got " +
                                std::to_string(emulated_latency) + ")");
  }
}

RealTimeIterationMpc::RealTimeIterationMpc(std::shared_ptr<const OptimalControlProblem> problem,
                                           MpcSettings settings, Matrix u_cold_start)
    : settings_((settings.validate(), std::move(settings))),
      solver_(std::move(problem), settings_.solver),
      u_cold_start_(std::move(u_cold_start)),
      plan_(solver_.problem().stateDim(), solver_.problem().inputDim(),
            settings_.solver.num_nodes + 1) {
  if (u_cold_start_.rows() != solver_.problem().inputDim() ||
      u_cold_start_.cols() != settings_.solver.num_nodes) {
    throw std::invalid_argument(
        "mpc: the cold-start input guess must be " + std::to_string(solver_.problem().inputDim()) +
        "x" + std::to_string(settings_.solver.num_nodes) + " (got " +
        std::to_string(u_cold_start_.rows()) + "x" + std::to_string(u_cold_start_.cols()) + ")");
  }
}

void RealTimeIterationMpc::warmStart(double t, ConstVectorRef x) {
  if (has_plan_) {
    solver_.initialize(t, x, plan_);
  } else {
    solver_.initialize(t, x, u_cold_start_);
  }
}

const SolverResult& RealTimeIterationMpc::update(double t, ConstVectorRef x) {
  solver_.problem().preSolve();
  const bool warm = has_plan_;
  warmStart(t, x);
  const SolverResult* solved =
      &solver_.iterate(warm ? settings_.iterations_per_call : settings_.cold_start_iterations);
  if (!solved->policy_valid && warm) {
    // The plan led nowhere from here: start again from the measured state and the nominal inputs,
    // more conservatively.
    ++restarts_;
    restart_reason_ = solved->message.empty() ? solverStatusName(solved->status) : solved->message;
    solver_.initialize(t, x, u_cold_start_);
    solved = &solver_.iterate(settings_.cold_start_iterations, settings_.restart_regularization);
    if (solved->policy_valid) {
      ++recoveries_;
    } else {
      has_plan_ = false;  // the next call is a cold start
    }
  }
  const SolverResult& result = *solved;
  if (result.policy_valid) {
    solver_.fillPolicy(plan_);
    plan_.setStamp(t, next_id_++);
    has_plan_ = true;
  }
  return result;
}

}  // namespace tether
