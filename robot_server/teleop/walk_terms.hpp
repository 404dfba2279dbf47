#pragma once
// The walk plan's terms in the legged problem: the base on its reference (a cost), the swing feet
// on their paths to the footholds (a projected equality). Both read the plan the MPC took for this
// solve (WalkPlanBoard::solvePlan).

#include <memory>

#include "robot_server/ocp/constraint.hpp"
#include "robot_server/ocp/cost.hpp"
#include "robot_server/teleop/centroidal_model.hpp"
#include "robot_server/teleop/robot_workspace.hpp"
#include "robot_server/teleop/walk_plan.hpp"

namespace tether {

/// l = 1/2 (w_p |p_b,xy - p_ref(t)|^2 + w_psi (psi - psi_ref(t))^2 + w_v |h_xy / m - v_ref(t)|^2)
/// on the state (h_com, q_b = (x, y, z, yaw, pitch, roll), q_j); the reference is the plan's
/// baseReference.
class BaseTrackingCost final : public StageCost {
 public:
  BaseTrackingCost(std::shared_ptr<const WalkPlanBoard> board, double mass);
  double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                 TermData& data, QuadraticModel& model) const override;

 private:
  struct Errors {
    Eigen::Vector2d position, velocity;
    double yaw;
  };
  Errors errors(double t, ConstVectorRef x) const;

  std::shared_ptr<const WalkPlanBoard> board_;
  double mass_;
};

/// g = v_foot(x, u) - v_path(t) - K (p_path(t) - p_foot(q)) (3), K = diag(k_xy, k_xy, k_z): a
/// swing foot on its swingPath to the foothold. Only meaningful while the foot swings.
class SwingFootPathConstraint final : public StateInputConstraint {
 public:
  SwingFootPathConstraint(CentroidalModelInfo info, int foot,
                          std::shared_ptr<const WalkPlanBoard> board, double gain_xy,
                          double gain_z);
  int dim() const override { return 3; }
  std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const override;
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  Eigen::Vector3d residual(double t, const CentroidalModelCache& cache) const;

  CentroidalModelInfo info_;
  int foot_;
  std::shared_ptr<const WalkPlanBoard> board_;
  Eigen::Vector3d gain_;
};

}  // namespace tether
