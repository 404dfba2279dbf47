#pragma once
// The per-thread workspace of the rigid-body algorithms, preallocated for one RobotModel.

#include <vector>

#include <Eigen/Core>

#include "common/model/robot_model.hpp"
#include "common/model/spatial.hpp"
#include "common/se3.hpp"

namespace tether {

/// Results and intermediates of the algorithms; sized once, so the algorithms never allocate.
/// Spatial quantities are world-frame at the world origin, (angular; linear); Jacobians and the
/// centroidal quantities handed to users are (linear; angular), world-aligned.
template <typename Scalar_>
struct RobotDataTpl {
  using Scalar = Scalar_;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Matrix3X = Eigen::Matrix<Scalar, 3, Eigen::Dynamic>;
  using Matrix6X = Eigen::Matrix<Scalar, 6, Eigen::Dynamic>;
  using Vector3 = Vector3T<Scalar>;
  using Vector6 = Vector6T<Scalar>;

  explicit RobotDataTpl(const RobotModel& model)
      : body_placement(model.numBodies()),
        motion_subspace(model.numBodies(), Vector6::Zero()),
        body_inertia(model.numBodies()),
        composite_inertia(model.numBodies()),
        body_velocity(model.numBodies(), Vector6::Zero()),
        body_acceleration(model.numBodies(), Vector6::Zero()),
        body_force(model.numBodies(), Vector6::Zero()),
        frame_placement(model.numFrames()),
        frame_jacobian(model.numFrames(), Matrix6X::Zero(6, model.nv)),
        mass_matrix(MatrixX::Zero(model.nv, model.nv)),
        tau(VectorX::Zero(model.nv)),
        zero_nv(VectorX::Zero(model.nv)),
        com(Vector3::Zero()),
        com_jacobian(Matrix3X::Zero(3, model.nv)),
        centroidal_momentum_matrix(Matrix6X::Zero(6, model.nv)),
        centroidal_momentum(Vector6::Zero()) {}

  std::vector<TransformT<Scalar>> body_placement;  // T_world_body
  std::vector<Vector6> motion_subspace;            // S_i: body i's motion per unit v(i)
  std::vector<WorldInertiaT<Scalar>> body_inertia;
  std::vector<WorldInertiaT<Scalar>> composite_inertia;  // body i and its descendants
  std::vector<Vector6> body_velocity;
  std::vector<Vector6> body_acceleration;
  std::vector<Vector6> body_force;
  std::vector<TransformT<Scalar>> frame_placement;  // T_world_frame
  std::vector<Matrix6X> frame_jacobian;             // (linear; angular) at the frame origin
  MatrixX mass_matrix;
  VectorX tau;
  VectorX zero_nv;  // a zero velocity / acceleration, for the algorithms that need one
  Scalar total_mass = Scalar(0);
  Vector3 com;
  Matrix3X com_jacobian;
  Matrix6X centroidal_momentum_matrix;  // A(q) = [A_b, A_j]: h_com = A v
  Vector6 centroidal_momentum;          // h_com: linear, then angular about the CoM
};

using RobotData = RobotDataTpl<double>;

}  // namespace tether
