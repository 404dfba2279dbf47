#include "robot_server/teleop/oracle_controller.hpp"

#include <algorithm>
#include <utility>

namespace tether {

MpcSettings OracleController::oracleSettings(const TeleopMpcSettings& settings) {
  MpcSettings out = settings.toMpcSettings();
  out.iterations_per_call = settings.oracle_iterations;
  out.cold_start_iterations = std::max(settings.oracle_iterations, settings.cold_start_iterations);
  out.solver.max_iterations = out.cold_start_iterations;
  return out;
}

OracleController::OracleController(std::shared_ptr<const OptimalControlProblem> problem,
                                   const TeleopMpcSettings& settings, Matrix u_cold_start)
    : mpc_(std::move(problem), oracleSettings(settings), std::move(u_cold_start)) {}

const SolverResult& OracleController::input(double t, ConstVectorRef x_aug, VectorRef u_out) {
  const SolverResult& result = mpc_.update(t, x_aug);
  if (mpc_.hasPlan()) mpc_.plan().nominalInput(t, u_out);
  return result;
}

}  // namespace tether
