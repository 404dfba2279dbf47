#pragma once
// The `oracle` mode (benchmark only): the MPC re-solved to convergence at every whole-body
// controller tick with the true target, so there is no MPC delay at all; the input is the
// optimum's u_bar(t). The limit the other modes are measured against.

#include <memory>

#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/teleop/teleop_settings.hpp"

namespace tether {

class OracleController {
 public:
  /// settings.oracle_iterations iterations per tick (warm started from the previous tick).
  OracleController(std::shared_ptr<const OptimalControlProblem> problem,
                   const TeleopMpcSettings& settings, Matrix u_cold_start);

  /// Solves at (t, x') and writes u_bar(t) of the new optimum; returns the solver's result.
  const SolverResult& input(double t, ConstVectorRef x_aug, VectorRef u_out);
  const FeedbackPolicy& plan() const { return mpc_.plan(); }

 private:
  static MpcSettings oracleSettings(const TeleopMpcSettings& settings);
  RealTimeIterationMpc mpc_;
};

}  // namespace tether
