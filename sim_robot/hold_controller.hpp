#pragma once
// The bring-up controller and the drive's fallback: joint-space PD around a reference pose plus
// gravity compensation from the rigid-body model. As the fallback when commands stop it freezes at
// the measured posture (freeze()), as a real drive does: it never pulls towards a nominal pose, so
// it pushes no harder into a contact than gravity compensation alone. For a floating base standing
// on its feet the compensation is contact-consistent: tau = S (g(q) - J_c(q)^T f_c), with the
// minimum-norm foot forces f_c that carry the base (J_c,b^T f_c = g_b), so the legs hold the body's
// weight, not only their own.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "sim_robot/sim_config.hpp"
#include "sim_robot/sim_world.hpp"

namespace tether {

class HoldController {
 public:
  /// joint_names: the simulator's joint order; effort: the matching limits (they scale the gains);
  /// foot_frames: the model frames that carry a floating base (ignored for a fixed base);
  /// time_step: the physics step, which bounds the gains an explicit PD can use on a joint of
  /// small inertia (kp <= 0.5 m/dt^2, kd <= 0.5 m/dt, m the joint's effective inertia at the
  /// nominal pose, 1 / (M^-1)_jj): the wrist roll's 2e-4 kg m^2 would otherwise go unstable.
  HoldController(const RobotModel& model, const std::vector<std::string>& joint_names,
                 const Eigen::VectorXd& effort, const std::vector<std::string>& foot_frames,
                 const HoldSettings& gains, double time_step);

  /// The model's nominal joint positions (<tether:nominal>) in simulator order.
  const Eigen::VectorXd& nominalJointPosition() const { return nominal_; }
  /// The model's nominal root pose (floating base; identity for a fixed base).
  Transform nominalBasePose() const;
  void setReference(const Eigen::VectorXd& joint_position) { reference_ = joint_position; }
  /// Holds the measured joint positions from now on (the moment the fallback engages).
  void freeze(const SimState& measured) { reference_ = measured.joint_position; }
  const Eigen::VectorXd& reference() const { return reference_; }

  /// Gravity compensation at the measured state (simulator order). Allocates nothing.
  const Eigen::VectorXd& gravityCompensation(const SimState& state);
  /// PD + gravity compensation (simulator order). Allocates nothing.
  const Eigen::VectorXd& torque(const SimState& state);

  /// Model configuration q for a simulator state (base: floatingBaseCoordinates, yaw in (-pi, pi]).
  void toModelConfiguration(const SimState& state, Eigen::VectorXd& q) const;
  const Eigen::VectorXd& kp() const { return kp_; }
  const Eigen::VectorXd& kd() const { return kd_; }

 private:
  const RobotModel& model_;
  RobotData data_;
  std::vector<int> model_index_;  // per simulator joint: index into q / v
  std::vector<int> foot_frames_;
  Eigen::VectorXd kp_, kd_;
  Eigen::VectorXd nominal_, reference_;
  Eigen::VectorXd q_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> contact_base_jacobian_;  // rows of J_c for the base
  Eigen::MatrixXd contact_jacobian_;                                // J_c (3 per foot) x nv
  Eigen::VectorXd foot_forces_;
  Eigen::VectorXd generalized_;  // nv
  Eigen::VectorXd gravity_, torque_;
};

}  // namespace tether
