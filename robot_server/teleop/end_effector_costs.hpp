#pragma once
// The paper's end-effector tracking cost: position error against the target x_d read from the
// (augmented) state, and a fixed end-effector orientation, or (the 6-DoF stretch) an orientation
// target read from the augmented state. The robot's configuration q sits at
// [q_offset, q_offset + nq) of the state (0 for the arm, 6 for the legged manipulator). Their data
// (RobotTermData) reads the kinematics of the worker's RobotWorkspace.

#include <memory>

#include <Eigen/Core>

#include "robot_server/ocp/cost.hpp"
#include "robot_server/teleop/robot_workspace.hpp"

namespace tether {

/// Largest configuration the end-effector terms take (their scratch lives on the stack).
inline constexpr int kMaxConfigurationDim = 64;

/// Where a kinematic term finds the robot's configuration and its frame.
struct FrameInState {
  std::shared_ptr<const SharedRobotModel> model;
  int frame = -1;
  int q_offset = 0;
};

/// l = 1/2 (p_ee(q) - x_d)' Q (p_ee(q) - x_d), x_d = x[x_d_offset, x_d_offset + 3), Q diagonal.
/// Gauss-Newton Hessian, exact gradient. With engaged_offset >= 0, Q = Q_0 + s_o (Q_target - Q_0),
/// s_o = x[engaged_offset] the operator's orientation switch (a parameter: its derivatives are not
/// formed): a stiffer position while the orientation target pulls on the same joints.
class EndEffectorPositionCost final : public StageCost {
 public:
  EndEffectorPositionCost(FrameInState ee, int x_d_offset, Eigen::Vector3d weights,
                          int engaged_offset = -1,
                          Eigen::Vector3d target_weights = Eigen::Vector3d::Zero());
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                 TermData& data, QuadraticModel& model) const override;
  /// p_ee(q) - x_d at state x.
  Eigen::Vector3d error(ConstVectorRef x, TermData& data) const;

 private:
  Eigen::Vector3d weightsAt(ConstVectorRef x) const;

  FrameInState ee_;
  int x_d_offset_;
  Eigen::Vector3d weights_;
  int engaged_offset_;
  Eigen::Vector3d target_weights_;
};

/// l = w/2 ||R_ee(q) - R_ref||_F^2 = w (3 - tr(R_ref' R_ee)): a fixed end-effector orientation.
/// Gauss-Newton on the nine entries of R_ee - R_ref (dR/dq_k = [omega_k]x R), exact gradient.
class EndEffectorOrientationCost final : public StageCost {
 public:
  EndEffectorOrientationCost(FrameInState ee, Eigen::Matrix3d rotation_ref, double weight);
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                 TermData& data, QuadraticModel& model) const override;

 private:
  FrameInState ee_;
  Eigen::Matrix3d rotation_ref_;
  double weight_;
};

/// l = w/2 ||R_ee(q) - R_d(theta_d)||_F^2, R_d = Exp(theta_d) R_ref, theta_d =
/// x[theta_offset, theta_offset + 3) (the augmented orientation target of target_augmentation.hpp).
/// At theta_d = 0 it is EndEffectorOrientationCost. Gauss-Newton on the nine entries of R_ee - R_d
/// (dR_ee/dq_k = [omega_k]x R_ee, dR_d/dtheta_k = [J_l(theta_d) e_k]x R_d), exact gradient.
/// With engaged_offset >= 0 the weight is w + s_o (target_weight - w), s_o = x[engaged_offset]
/// the operator's orientation switch (a parameter: its derivatives are not formed).
class EndEffectorOrientationTargetCost final : public StageCost {
 public:
  EndEffectorOrientationTargetCost(FrameInState ee, Eigen::Matrix3d rotation_ref, int theta_offset,
                                   double weight, int engaged_offset = -1,
                                   double target_weight = 0.0);
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                 TermData& data, QuadraticModel& model) const override;
  /// The target orientation R_d at state x.
  Eigen::Matrix3d targetRotation(ConstVectorRef x) const;

 private:
  FrameInState ee_;
  Eigen::Matrix3d rotation_ref_;
  double weightAt(ConstVectorRef x) const;

  int theta_offset_;
  double weight_;
  int engaged_offset_;
  double target_weight_;
};

}  // namespace tether
