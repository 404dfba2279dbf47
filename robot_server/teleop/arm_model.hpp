#pragma once
// The fixed-base arm, kinematic as in OCS2's manipulator examples (x = q_j, u = v_j), and its
// target-augmented teleoperation problem: end-effector position against x_d from the state, fixed
// orientation (or the augmented orientation target, task.augment.orientation), soft nominal
// posture, joint position and velocity limits by relaxed barrier.

#include <memory>
#include <string>
#include <vector>

#include "common/model/robot_setup.hpp"
#include "robot_server/ocp/problem.hpp"
#include "robot_server/teleop/end_effector_costs.hpp"
#include "robot_server/teleop/teleop_ocp.hpp"
#include "robot_server/teleop/teleop_settings.hpp"

namespace tether {

/// dq_j/dt = v_j.
class ArmKinematicSystem final : public ContinuousSystem {
 public:
  explicit ArmKinematicSystem(int num_joints) : n_(num_joints) {}
  int stateDim() const override { return n_; }
  int inputDim() const override { return n_; }
  void flow(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data,
            VectorRef dxdt) const override;
  void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data, VectorRef dxdt,
                 MatrixRef A, MatrixRef B) const override;

 private:
  int n_;
};

/// The problem of a fixed-base robot; throws std::invalid_argument for a floating base.
TeleopOcp buildArmOcp(const RobotSetup& robot, const ArmTaskSettings& settings,
                      ControllerMode mode);

/// Box limits lower <= z_i <= upper on single state or input entries by the relaxed barrier,
/// sum_i B(z_i - lower_i) + B(upper_i - z_i), as a stage cost with a diagonal Hessian: the same
/// integrated value a problem inequality would add to the merit, without dense Jacobian products.
class BoxBarrierCost final : public StageCost {
 public:
  struct Bound {
    bool on_input = false;
    int index = 0;
    double lower = 0.0;
    double upper = 0.0;
    // 0: the relaxed barrier over the whole range (its pull -mu/h reaches into the middle); > 0:
    // only within margin of a limit, shifted to zero value and slope at the margin (C1), and
    // exactly zero between: the interior exerts no pull.
    double margin = 0.0;
  };
  BoxBarrierCost(std::vector<Bound> bounds, RelaxedBarrier barrier);
  double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                 TermData& data, QuadraticModel& model) const override;

 private:
  std::vector<Bound> bounds_;
  RelaxedBarrier barrier_;
};

/// Joint position limits on the state block [q_offset + base dofs, ...) and velocity limits
/// |v_j| <= v_max on the input block [v_offset, v_offset + n), n the actuated joints, as one
/// BoxBarrierCost named "joint_limits"; continuous joints get no position limit.
/// The joints' position-limit margins for addJointLimits: 20 % of the joint's range, or half the
/// nominal's distance to its nearer limit if less (the nominal in the flat), for every joint when
/// all, else for each joint that moves neither the end effector nor a foot (a
/// gripper's fingers, a head): such a joint is held at its nominal, which the barrier's pull
/// towards mid-range would move it from; 0 (the relaxed barrier over the whole range) elsewhere.
/// Empty when no joint gets one.
std::vector<double> jointLimitMargins(const RobotModel& model, int ee_frame,
                                      const std::vector<int>& foot_frames, bool all);

/// position_margins: per actuated joint, its position bound's margin (empty: 0 for all).
void addJointLimits(OptimalControlProblem& problem, const RobotModel& model, int q_offset,
                    int v_offset, const RelaxedBarrier& barrier,
                    const std::vector<double>& position_margins = {});

/// Adds "ee_position" to problem: EndEffectorPositionCost against x_d with the task's
/// ee_position_weight, and ee_position_target_weight while the operator sends an orientation (when
/// the layout has s_o and that weight is set).
void addEndEffectorPositionCost(OptimalControlProblem& problem, const TeleopOcp& ocp,
                                const FrameInState& ee, const EndEffectorTaskSettings& task);

/// Adds "ee_orientation" to problem: EndEffectorOrientationTargetCost on the augmented target when
/// ocp.layout.extensions.orientation, EndEffectorOrientationCost (fixed R_ref) otherwise; R_ref is
/// ocp.ee_rotation_ref.
void addEndEffectorOrientationCost(OptimalControlProblem& problem, const TeleopOcp& ocp,
                                   const FrameInState& ee, double weight);

}  // namespace tether
