#pragma once
// The `oracle` mode (benchmark only): the MPC re-solved to convergence at every whole-body
// controller tick with the true target, so there is no MPC delay at all; the input is the
// optimum's u_bar(t). The limit the other modes are measured against.
//
// Where each solve starts. The server hands the WBC the plan's x_bar(t) as its posture reference
// (plus the integrated feedback, none here). Solved from the measured state at every tick, the
// plan would start where the robot already is: x_bar(t) = x_measured, no position error for the
// WBC's PD at all, only its velocity term (kd) pulling toward v_bar: the robot then lags the plan
// by about 1/kd (25 ms), and that made the "oracle" 4x worse than `augmented`, whose 14-28 ms old
// plans give the PD a real trajectory to follow. So the oracle plans, as every MPC does between
// its observations, along its own trajectory: each tick starts from the previous optimum's
// x_bar(t) (the state the WBC was asked to reach) with the newest target, i.e. the exact
// re-solve that the augmented policy's u_bar + K_aug (x_aug - x_bar_aug) approximates to first
// order. It re-anchors on the measured state when there is no plan yet, when t has left the plan,
// or when the robot has strayed from the plan by more than the anchor tolerance (a contact, a
// hold, a fault): it never drifts away from the robot it commands.

#include <memory>

#include "robot_server/mpc/real_time_iteration.hpp"
#include "robot_server/teleop/teleop_settings.hpp"

namespace tether {

/// Where a solve starts: at the given (measured) state every time, or along the oracle's own
/// trajectory (re-anchored as above): what the server uses.
enum class OracleStart { kMeasured, kOwnTrajectory };

struct OracleAnchorTolerance {
  double configuration = 0.05;  // |q_plan - q_measured|_inf (rad, m) beyond which to re-anchor
  double momentum = 5.0;        // |h_com,plan - h_com,measured|_inf (kg m/s, kg m^2/s), floating
};

class OracleController {
 public:
  /// settings.oracle_iterations iterations per tick (warm started from the previous tick). The
  /// problem's dynamics must be target-augmented (x' = (x, x_d, v_d, ...)); q_offset: where the
  /// configuration starts in x (6 for the legged manipulator after h_com, 0 for the arm; -1: 6 when
  /// the dynamics are the centroidal model, else 0). Throws std::invalid_argument otherwise.
  OracleController(std::shared_ptr<const OptimalControlProblem> problem,
                   const TeleopMpcSettings& settings, Matrix u_cold_start, int q_offset = -1,
                   OracleAnchorTolerance tolerance = {});

  /// Solves at t and writes u_bar(t) of the new optimum. x_measured: (x, x_d, v_d, ...) from the
  /// measured robot state and the true target. kMeasured: the solve starts at x_measured;
  /// kOwnTrajectory: at the previous optimum's x_bar(t) with the target block of x_measured (or at
  /// x_measured when re-anchoring, see above). Allocates nothing.
  const SolverResult& input(double t, ConstVectorRef x_measured, VectorRef u_out,
                            OracleStart start = OracleStart::kMeasured);
  const FeedbackPolicy& plan() const { return mpc_.plan(); }
  /// The observation of the last solve and whether it was the measured state.
  const Vector& observation() const { return x_obs_; }
  bool anchored() const { return anchored_; }
  /// Solves since construction that started from the measured state.
  long anchors() const { return anchors_; }
  /// The next solve starts from the measured state.
  void reset() { force_anchor_ = true; }

 private:
  static MpcSettings oracleSettings(const TeleopMpcSettings& settings);
  bool strayed(ConstVectorRef x_measured) const;

  RealTimeIterationMpc mpc_;
  int base_dim_, q_offset_;
  OracleAnchorTolerance tolerance_;
  Vector x_obs_;
  bool anchored_ = false;
  bool force_anchor_ = true;
  long anchors_ = 0;
};

}  // namespace tether
