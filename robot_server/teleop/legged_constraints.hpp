#pragma once
// Constraints of the legged manipulator: stance feet at zero velocity (projected equality), swing
// feet at zero force and normal velocity tracking the gait's swing height profile (projected
// equalities), friction cones on the stance forces, and self-collision signed distances of arm
// points against the LiDAR cage cylinder and the base box (relaxed barriers). The kinematic ones
// read the worker's RobotWorkspace through their data (RobotTermData).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "robot_server/ocp/constraint.hpp"
#include "robot_server/teleop/centroidal_model.hpp"
#include "robot_server/teleop/gait.hpp"
#include "robot_server/teleop/robot_workspace.hpp"

namespace tether {

/// g = velocity of the foot (world, 3) = J_p(q) (v_b(x, u), v_j).
class StanceFootVelocityConstraint final : public StateInputConstraint {
 public:
  StanceFootVelocityConstraint(CentroidalModelInfo info, int foot);
  int dim() const override { return 3; }
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  CentroidalModelInfo info_;
  int foot_;
};

/// g = f_foot (3): a swing foot carries no force. Linear in u.
class SwingFootForceConstraint final : public StateInputConstraint {
 public:
  SwingFootForceConstraint(int num_inputs, int foot);
  int dim() const override { return 3; }
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  int force_offset_;
};

/// g = (v_x,foot, v_y,foot, v_z,foot(x, u) - v_z,ref(t) - k (z_ground + z_ref(t) - z_foot(q))) (3):
/// the swing foot steps in place (no horizontal velocity: a manipulating quadruped trots on the
/// spot, and free horizontal swings of ~17 cm spoiled the touch-downs) and its normal (world z)
/// velocity tracks the time derivative of the gait's swing height profile, with
/// an optional position feedback k >= 0 (1/s) towards the profile above a flat ground at
/// z_ground (k = 0: pure velocity tracking). Only meaningful while the foot swings. With explicit
/// Euler nodes the feedback weights the reference's per-node truncation (dt^2/2 z_ref'') instead
/// of letting it telescope: at 0.02 s nodes and k = 20 1/s the plan's apex overshoots by ~1 cm
/// (k = 0: ~6 mm, from the leg's kinematic curvature), hence k = 0 by default.
class SwingFootVelocityConstraint final : public StateInputConstraint {
 public:
  SwingFootVelocityConstraint(CentroidalModelInfo info, int foot,
                              std::shared_ptr<const GaitSchedule> gait, double ground_height,
                              double position_gain);
  int dim() const override { return 3; }
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  double reference(double t, const CentroidalModelCache& cache) const;

  CentroidalModelInfo info_;
  int foot_;
  std::shared_ptr<const GaitSchedule> gait_;
  double ground_height_, position_gain_;
};

/// h = mu f_z - sqrt(f_x^2 + f_y^2 + eps^2) >= 0 on a flat ground (normal z): inside the cone and
/// pushing (eps smooths the apex).
class FrictionConeConstraint final : public StateInputConstraint {
 public:
  FrictionConeConstraint(int force_offset, double mu, double eps = 1e-2);
  int dim() const override { return 1; }
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;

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

/// A cylinder or a box fixed to the base, turned by rotation (R_base_shape) about its centre.
struct BaseObstacle {
  enum class Kind { kCylinder, kBox };
  Kind kind = Kind::kBox;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  BaseCylinder cylinder;  // kCylinder
  BaseBox box;            // kBox
  std::string name;       // the link it belongs to, for messages
};

/// Signed distance of p (base frame) to the cylinder / box and its gradient.
double signedDistance(const BaseCylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d* grad);
double signedDistance(const BaseBox& b, const Eigen::Vector3d& p, Eigen::Vector3d* grad);
double signedDistance(const BaseObstacle& o, const Eigen::Vector3d& p, Eigen::Vector3d* grad);

/// h_ij = d(point_i, body_j) - radius_i - margin >= 0 for each arm point (a frame origin with a
/// sphere radius) and each obstacle fixed to the base; rows ordered point-major (the obstacles in
/// their order for each point).
class SelfCollisionConstraint final : public StateInputConstraint {
 public:
  struct Point {
    int frame = -1;
    double radius = 0.0;
  };
  SelfCollisionConstraint(std::shared_ptr<const SharedRobotModel> model, int q_offset,
                          int base_frame, std::vector<Point> points,
                          std::vector<BaseObstacle> obstacles, double margin);
  int dim() const override { return static_cast<int>(points_.size() * obstacles_.size()); }
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;
  /// Smallest clearance of the point spheres to obstacles[obstacle], d - radius (the margin not
  /// subtracted): for the shipped quadruped's LiDAR cage, the paper's experiment 3 figure. Makes
  /// its own data (allocates): for tests and reports, not the solver.
  double minClearance(ConstVectorRef x, int obstacle) const;
  const std::vector<BaseObstacle>& obstacles() const { return obstacles_; }
  /// Index into obstacles() of the one named name (its link), or -1.
  int findObstacle(const std::string& name) const;

 private:
  Eigen::Vector3d pointInBase(KinematicsCache& cache, int frame) const;

  std::shared_ptr<const SharedRobotModel> model_;
  int q_offset_, base_frame_;
  std::vector<Point> points_;
  std::vector<BaseObstacle> obstacles_;
  double margin_;
};

}  // namespace tether
