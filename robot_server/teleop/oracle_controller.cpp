#include "robot_server/teleop/oracle_controller.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "robot_server/ocp/target_augmentation.hpp"
#include "robot_server/teleop/centroidal_model.hpp"

namespace tether {
namespace {

const TargetAugmentedSystem& augmentedDynamics(const OptimalControlProblem& problem) {
  const auto* system = dynamic_cast<const TargetAugmentedSystem*>(&problem.dynamics());
  if (!system) {
    throw std::invalid_argument(
        "teleop: OracleController needs target-augmented dynamics (x' = (x, x_d, v_d))");
  }
  return *system;
}

int configurationOffset(const TargetAugmentedSystem& system, int q_offset) {
  if (q_offset < 0) {
    const auto* discrete = dynamic_cast<const DiscretizedSystem*>(&system.unaugmented());
    const bool centroidal =
        discrete && dynamic_cast<const CentroidalSystem*>(&discrete->continuous()) != nullptr;
    q_offset = centroidal ? 6 : 0;
  }
  if (q_offset >= system.layout().base_dim) {
    throw std::invalid_argument(
        "teleop: OracleController: configuration offset " + std::to_string(q_offset) +
        " is not inside the state of dimension " + std::to_string(system.layout().base_dim));
  }
  return q_offset;
}

}  // namespace

MpcSettings OracleController::oracleSettings(const TeleopMpcSettings& settings) {
  MpcSettings out = settings.toMpcSettings();
  out.iterations_per_call = settings.oracle_iterations;
  out.cold_start_iterations = std::max(settings.oracle_iterations, settings.cold_start_iterations);
  out.solver.max_iterations = out.cold_start_iterations;
  return out;
}

OracleController::OracleController(std::shared_ptr<const OptimalControlProblem> problem,
                                   const TeleopMpcSettings& settings, Matrix u_cold_start,
                                   int q_offset, OracleAnchorTolerance tolerance)
    : mpc_(std::move(problem), oracleSettings(settings), std::move(u_cold_start)),
      base_dim_(augmentedDynamics(mpc_.solver().problem()).layout().base_dim),
      q_offset_(configurationOffset(augmentedDynamics(mpc_.solver().problem()), q_offset)),
      tolerance_(tolerance),
      x_obs_(Vector::Zero(mpc_.solver().problem().stateDim())) {
  if (!(tolerance_.configuration > 0.0) || !(tolerance_.momentum > 0.0)) {
    throw std::invalid_argument(
        "teleop: OracleController: anchor tolerances must be > 0 (got configuration " +
        std::to_string(tolerance_.configuration) + ", momentum " +
        std::to_string(tolerance_.momentum) + ")");
  }
}

bool OracleController::strayed(ConstVectorRef x_measured) const {
  const int nq = base_dim_ - q_offset_;
  const double dq =
      (x_obs_.segment(q_offset_, nq) - x_measured.segment(q_offset_, nq)).cwiseAbs().maxCoeff();
  const double dh =
      q_offset_ == 0 ? 0.0
                     : (x_obs_.head(q_offset_) - x_measured.head(q_offset_)).cwiseAbs().maxCoeff();
  return !(dq <= tolerance_.configuration) || !(dh <= tolerance_.momentum);
}

const SolverResult& OracleController::input(double t, ConstVectorRef x_measured, VectorRef u_out,
                                            OracleStart start) {
  if (x_measured.size() != x_obs_.size() || u_out.size() != mpc_.solver().problem().inputDim()) {
    throw std::invalid_argument("teleop: OracleController::input: the state must have " +
                                std::to_string(x_obs_.size()) + " rows and the input " +
                                std::to_string(mpc_.solver().problem().inputDim()));
  }
  const FeedbackPolicy& plan = mpc_.plan();
  anchored_ = start == OracleStart::kMeasured || force_anchor_ || !mpc_.hasPlan() || plan.empty() ||
              t < plan.times()(0) || t > plan.times()(plan.numNodes() - 1);
  if (!anchored_) {
    // The robot block from the previous optimum at t, the target block from the true target.
    plan.nominalState(t, x_obs_);
    anchored_ = strayed(x_measured);
  }
  if (anchored_) {
    x_obs_.head(base_dim_) = x_measured.head(base_dim_);
    ++anchors_;
  }
  x_obs_.tail(x_obs_.size() - base_dim_) = x_measured.tail(x_measured.size() - base_dim_);
  const SolverResult& result = mpc_.update(t, x_obs_);
  if (result.policy_valid) force_anchor_ = false;
  if (mpc_.hasPlan()) mpc_.plan().nominalInput(t, u_out);
  return result;
}

}  // namespace tether
