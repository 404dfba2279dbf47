#pragma once
// Constraints of the legged manipulator: stance feet at zero velocity (projected equality),
// friction cones on the stance forces, and self-collision signed distances of arm points against
// the LiDAR cage cylinder and the base box (relaxed barriers).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "robot_server/ocp/constraint.hpp"
#include "robot_server/teleop/centroidal_model.hpp"

namespace tether {

/// g = velocity of the foot (world, 3) = J_p(q) (v_b(x, u), v_j).
class StanceFootVelocityConstraint final : public StateInputConstraint {
 public:
  StanceFootVelocityConstraint(CentroidalModelInfo info, int foot);
  int dim() const override { return 3; }
  void value(double t, ConstVectorRef x, ConstVectorRef u, VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, VectorRef g,
                           MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  CentroidalModelInfo info_;
  int foot_;
};

/// h = mu f_z - sqrt(f_x^2 + f_y^2 + eps^2) >= 0 on a flat ground (normal z): inside the cone and
/// pushing (eps smooths the apex).
class FrictionConeConstraint final : public StateInputConstraint {
 public:
  FrictionConeConstraint(int force_offset, double mu, double eps = 1e-2);
  int dim() const override { return 1; }
  void value(double t, ConstVectorRef x, ConstVectorRef u, VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, VectorRef g,
                           MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  int force_offset_;
  double mu_, eps_;
};

/// Collision bodies fixed to the base, in the base frame.
struct BaseCylinder {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // axis along the base z
  double radius = 0.0;
  double half_height = 0.0;
};
struct BaseBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
};

/// Signed distance of p (base frame) to the cylinder / box and its gradient.
double signedDistance(const BaseCylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d* grad);
double signedDistance(const BaseBox& b, const Eigen::Vector3d& p, Eigen::Vector3d* grad);

/// h_ij = d(point_i, body_j) - radius_i - margin >= 0 for each arm point (a frame origin with a
/// sphere radius) and each collision body; rows ordered point-major (cage, box per point).
class SelfCollisionConstraint final : public StateInputConstraint {
 public:
  struct Point {
    int frame = -1;
    double radius = 0.0;
  };
  SelfCollisionConstraint(std::shared_ptr<const SharedRobotModel> model, int q_offset,
                          int base_frame, std::vector<Point> points, BaseCylinder cage, BaseBox box,
                          double margin);
  int dim() const override { return 2 * static_cast<int>(points_.size()); }
  void value(double t, ConstVectorRef x, ConstVectorRef u, VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, VectorRef g,
                           MatrixRef dg_dx, MatrixRef dg_du) const override;
  /// Smallest clearance of the point spheres to the cage, d - radius (the margin not subtracted):
  /// the paper's experiment 3 figure.
  double minCageDistance(ConstVectorRef x) const;

 private:
  Eigen::Vector3d pointInBase(KinematicsCache& cache, int frame) const;

  std::shared_ptr<const SharedRobotModel> model_;
  int q_offset_, base_frame_;
  std::vector<Point> points_;
  BaseCylinder cage_;
  BaseBox box_;
  double margin_;
};

}  // namespace tether
