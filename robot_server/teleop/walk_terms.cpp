#include "robot_server/teleop/walk_terms.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace tether {
namespace {

constexpr int kMomentum = 0;  // h_com's linear part in x
constexpr int kBaseX = 6;     // q_b's (x, y) in x
constexpr int kBaseYaw = 9;   // q_b's yaw

}  // namespace

BaseTrackingCost::BaseTrackingCost(std::shared_ptr<const WalkPlanBoard> board, double mass)
    : board_(std::move(board)), mass_(mass) {
  if (!board_) throw std::invalid_argument("teleop: BaseTrackingCost needs a walk plan");
  if (!(mass_ > 0.0)) throw std::invalid_argument("teleop: BaseTrackingCost: mass must be > 0");
}

BaseTrackingCost::Errors BaseTrackingCost::errors(double t, ConstVectorRef x) const {
  const BasePose2 ref = baseReference(board_->solvePlan(), t);
  Errors e;
  e.position = x.segment<2>(kBaseX) - ref.pose.head<2>();
  e.yaw = x(kBaseYaw) - ref.pose.z();
  e.velocity = x.segment<2>(kMomentum) / mass_ - ref.rate.head<2>();
  return e;
}

double BaseTrackingCost::value(double t, ConstVectorRef x, ConstVectorRef, TermData&) const {
  const WalkSettings& w = board_->model().settings;
  const Errors e = errors(t, x);
  return 0.5 *
         (w.base_position_weight * e.position.squaredNorm() + w.base_yaw_weight * e.yaw * e.yaw +
          w.base_velocity_weight * e.velocity.squaredNorm());
}

void BaseTrackingCost::addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u,
                                                 double scale, TermData& data,
                                                 QuadraticModel& model) const {
  const WalkSettings& w = board_->model().settings;
  const Errors e = errors(t, x);
  model.value += scale * value(t, x, u, data);
  model.dx.segment<2>(kBaseX) += scale * w.base_position_weight * e.position;
  model.dx(kBaseYaw) += scale * w.base_yaw_weight * e.yaw;
  model.dx.segment<2>(kMomentum) += scale * w.base_velocity_weight / mass_ * e.velocity;
  for (int i = 0; i < 2; ++i) {
    model.dxx(kBaseX + i, kBaseX + i) += scale * w.base_position_weight;
    model.dxx(kMomentum + i, kMomentum + i) += scale * w.base_velocity_weight / (mass_ * mass_);
  }
  model.dxx(kBaseYaw, kBaseYaw) += scale * w.base_yaw_weight;
}

SwingFootPathConstraint::SwingFootPathConstraint(CentroidalModelInfo info, int foot,
                                                 std::shared_ptr<const WalkPlanBoard> board,
                                                 double gain_xy, double gain_z)
    : info_(std::move(info)),
      foot_(foot),
      board_(std::move(board)),
      gain_(gain_xy, gain_xy, gain_z) {
  if (foot < 0 || foot >= info_.num_feet) {
    throw std::invalid_argument("teleop: SwingFootPathConstraint: foot " + std::to_string(foot) +
                                " not in [0, " + std::to_string(info_.num_feet) + ")");
  }
  if (!board_) throw std::invalid_argument("teleop: SwingFootPathConstraint needs a walk plan");
  if (!(gain_xy >= 0.0 && gain_z >= 0.0)) {
    throw std::invalid_argument("teleop: swing foot path gains must be >= 0");
  }
}

std::unique_ptr<TermData> SwingFootPathConstraint::createData(SharedData* shared) const {
  return std::make_unique<RobotTermData>(WorkspaceLink(shared, info_));
}

Eigen::Vector3d SwingFootPathConstraint::residual(double t,
                                                  const CentroidalModelCache& cache) const {
  const SwingFootReference path = swingPath(board_->model(), board_->solvePlan(), foot_, t);
  return cache.footVelocity(foot_) - path.velocity -
         gain_.cwiseProduct(path.position - cache.footPosition(foot_));
}

void SwingFootPathConstraint::value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                                    VectorRef g) const {
  CentroidalModelCache& cache = static_cast<RobotTermData&>(data).workspace.centroidal();
  cache.update(x, u, false);
  g = residual(t, cache);
}

void SwingFootPathConstraint::linearApproximation(double t, ConstVectorRef x, ConstVectorRef u,
                                                  TermData& data, VectorRef g, MatrixRef dg_dx,
                                                  MatrixRef dg_du) const {
  const WorkspaceLink& workspace = static_cast<RobotTermData&>(data).workspace;
  CentroidalModelCache& cache = workspace.centroidal();
  cache.update(x, u, true);
  g = residual(t, cache);
  const int nx = info_.stateDim();
  dg_dx.leftCols(nx) = cache.footVelocityDx(foot_);
  dg_dx.rightCols(dg_dx.cols() - nx).setZero();
  dg_du = cache.footVelocityDu(foot_);
  // + K dp_foot/dq: the base is a joint chain (nq = nv), so the frame Jacobian's linear rows.
  const int nq = info_.model->model().nq;
  KinematicsCache& kin = workspace->kinematicsAt(x.segment(6, nq));
  dg_dx.middleCols(6, nq) +=
      gain_.asDiagonal() * kin.jacobian(info_.foot_frames[foot_]).topRows<3>();
}

}  // namespace tether
