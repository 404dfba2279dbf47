#pragma once
// The paper's kinematic-centroidal model of a legged robot (Sec. III-A), with n_f feet:
//   x = (h_com, q_b, q_j), u = (f_c1..f_cn_f, v_j),
//   dh_com/dt = (sum f_ci + m g, sum (r_ci - r_com) x f_ci),
//   dq_b/dt = A_b(q)^-1 (h_com - A_j(q) v_j),  dq_j/dt = v_j,
// with exact analytic derivatives (no term dropped): d(A(q) v)/dq at fixed v by one recursion over
// the tree (CentroidalModelCache). The dynamics and the terms that need the same quantities at the
// same (x, u) share one per solver worker, in its RobotWorkspace (robot_workspace.hpp).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/LU>

#include "common/model/dynamics.hpp"
#include "common/model/robot_setup.hpp"
#include "robot_server/ocp/system.hpp"
#include "robot_server/teleop/kinematics_cache.hpp"

namespace tether {

/// Dimensions and frames of a legged robot's centroidal model (any number of feet from 2 to
/// kMaxFeet, with or without an arm).
struct CentroidalModelInfo {
  static constexpr int kMaxFeet = LeggedSetup::kMaxFeet;
  std::shared_ptr<const SharedRobotModel> model;  // floating base
  std::vector<int> foot_frames;                   // in the order of the force blocks of u
  int num_feet = 0;
  int num_joints = 0;  // n_a
  int stateDim() const { return 12 + num_joints; }
  int inputDim() const { return 3 * num_feet + num_joints; }
  double mass = 0.0;

  /// foot_names in the order of the force blocks of u; throws std::invalid_argument for a count
  /// outside [2, kMaxFeet] and std::out_of_range for an unknown frame.
  static CentroidalModelInfo create(std::shared_ptr<const SharedRobotModel> model,
                                    const std::vector<std::string>& foot_names);
};

/// d(A(q) v)/dq at fixed v (6 x nv, linear rows then angular about the CoM), after ccrba(q) in
/// data; body velocities of v are written to data.body_velocity. Exact, O(n).
void centroidalMomentumConfigurationDerivative(const RobotModel& model, RobotData& data,
                                               ConstVectorRef v, Eigen::Ref<Matrix> out);

/// The model quantities at the last (x, u), with or without derivatives (sized at construction;
/// update allocates nothing).
class CentroidalModelCache {
 public:
  explicit CentroidalModelCache(const CentroidalModelInfo& info);
  const CentroidalModelInfo& info() const { return info_; }

  /// x: the unaugmented state (first stateDim() entries are used), u the input.
  void update(ConstVectorRef x, ConstVectorRef u, bool derivatives);

  const Eigen::Matrix<double, 6, 1>& momentumRate() const { return h_dot_; }
  const Eigen::Matrix<double, 6, 1>& baseVelocity() const { return v_b_; }
  Eigen::Vector3d footPosition(int foot) const;
  Eigen::Vector3d footVelocity(int foot) const { return foot_velocity_.col(foot); }
  const Eigen::Vector3d& com() const { return data_.com; }

  // Derivatives (after update(..., true)); x columns over the unaugmented state.
  const Matrix& momentumRateDx() const { return dh_dot_dx_; }  // 6 x nx
  const Matrix& momentumRateDu() const { return dh_dot_du_; }  // 6 x nu
  const Matrix& baseVelocityDx() const { return dv_b_dx_; }    // 6 x nx
  const Matrix& baseVelocityDu() const { return dv_b_du_; }    // 6 x nu
  auto footVelocityDx(int foot) const { return df_vel_dx_.middleRows(3 * foot, 3); }
  auto footVelocityDu(int foot) const { return df_vel_du_.middleRows(3 * foot, 3); }

 private:
  void computeValues(ConstVectorRef x, ConstVectorRef u);
  void computeDerivatives(ConstVectorRef u);

  const CentroidalModelInfo info_;  // a copy: holds the model alive
  const RobotModel& model_;
  RobotData data_;
  int nx_, nu_, nj_, nv_;
  Vector x_, u_;
  bool has_values_ = false;
  bool has_derivatives_ = false;

  Vector q_, v_;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu_;
  Eigen::Matrix<double, 6, 1> h_dot_, v_b_;
  Eigen::Matrix3Xd foot_velocity_;  // 3 x num_feet
  Matrix dAv_dq_;                   // 6 x nv
  Matrix dh_dot_dx_, dh_dot_du_, dv_b_dx_, dv_b_du_, df_vel_dx_, df_vel_du_;
  Matrix Ab_inv_;          // 6 x 6
  Matrix lever_jacobian_;  // 3 x nv: d(r_foot - r_com)/dq
};

/// The flow map of the kinematic-centroidal model and its exact linearization.
class CentroidalSystem final : public ContinuousSystem {
 public:
  explicit CentroidalSystem(CentroidalModelInfo info) : info_(std::move(info)) {}
  int stateDim() const override { return info_.stateDim(); }
  int inputDim() const override { return info_.inputDim(); }
  /// A RobotSystemData on the shared RobotWorkspace (its own without one).
  std::unique_ptr<SystemData> createData(SharedData* shared = nullptr) const override;
  void flow(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data,
            VectorRef dxdt) const override;
  void linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data, VectorRef dxdt,
                 MatrixRef A, MatrixRef B) const override;
  const CentroidalModelInfo& info() const { return info_; }

 private:
  CentroidalModelInfo info_;
};

}  // namespace tether
