#include "robot_server/teleop/legged_constraints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace tether {

StanceFootVelocityConstraint::StanceFootVelocityConstraint(CentroidalModelInfo info, int foot)
    : info_(std::move(info)), foot_(foot) {
  if (foot < 0 || foot >= info_.num_feet) {
    throw std::invalid_argument("teleop: StanceFootVelocityConstraint: foot " +
                                std::to_string(foot) + " not in [0, " +
                                std::to_string(info_.num_feet) + ")");
  }
}

std::unique_ptr<TermData> StanceFootVelocityConstraint::createData(SharedData* shared) const {
  return std::make_unique<RobotTermData>(WorkspaceLink(shared, info_));
}

void StanceFootVelocityConstraint::value(double, ConstVectorRef x, ConstVectorRef u, TermData& data,
                                         VectorRef g) const {
  CentroidalModelCache& cache = static_cast<RobotTermData&>(data).workspace.centroidal();
  cache.update(x, u, false);
  g = cache.footVelocity(foot_);
}

void StanceFootVelocityConstraint::linearApproximation(double, ConstVectorRef x, ConstVectorRef u,
                                                       TermData& data, VectorRef g, MatrixRef dg_dx,
                                                       MatrixRef dg_du) const {
  CentroidalModelCache& cache = static_cast<RobotTermData&>(data).workspace.centroidal();
  cache.update(x, u, true);
  g = cache.footVelocity(foot_);
  const int nx = info_.stateDim();
  dg_dx.leftCols(nx) = cache.footVelocityDx(foot_);
  dg_dx.rightCols(dg_dx.cols() - nx).setZero();
  dg_du = cache.footVelocityDu(foot_);
}

SwingFootForceConstraint::SwingFootForceConstraint(int num_inputs, int foot)
    : force_offset_(3 * foot) {
  if (foot < 0 || force_offset_ + 3 > num_inputs) {
    throw std::invalid_argument("teleop: SwingFootForceConstraint: foot " + std::to_string(foot) +
                                " has no force block in u");
  }
}

void SwingFootForceConstraint::value(double, ConstVectorRef, ConstVectorRef u, TermData&,
                                     VectorRef g) const {
  g = u.segment<3>(force_offset_);
}

void SwingFootForceConstraint::linearApproximation(double, ConstVectorRef, ConstVectorRef u,
                                                   TermData&, VectorRef g, MatrixRef dg_dx,
                                                   MatrixRef dg_du) const {
  g = u.segment<3>(force_offset_);
  dg_dx.setZero();
  dg_du.setZero();
  dg_du.middleCols<3>(force_offset_).setIdentity();
}

SwingFootVelocityConstraint::SwingFootVelocityConstraint(CentroidalModelInfo info, int foot,
                                                         std::shared_ptr<const GaitSchedule> gait,
                                                         double ground_height, double position_gain)
    : info_(std::move(info)),
      foot_(foot),
      gait_(std::move(gait)),
      ground_height_(ground_height),
      position_gain_(position_gain) {
  if (foot < 0 || foot >= info_.num_feet) {
    throw std::invalid_argument("teleop: SwingFootVelocityConstraint: foot " +
                                std::to_string(foot) + " not in [0, " +
                                std::to_string(info_.num_feet) + ")");
  }
  if (!gait_) throw std::invalid_argument("teleop: SwingFootVelocityConstraint needs a gait");
  if (!(position_gain >= 0.0)) {
    throw std::invalid_argument("teleop: swing foot position gain must be >= 0");
  }
}

double SwingFootVelocityConstraint::reference(double t, const CentroidalModelCache& cache) const {
  const double z_ref = ground_height_ + gait_->swingHeightReference(foot_, t);
  return gait_->swingVelocityReference(foot_, t) +
         position_gain_ * (z_ref - cache.footPosition(foot_).z());
}

std::unique_ptr<TermData> SwingFootVelocityConstraint::createData(SharedData* shared) const {
  return std::make_unique<RobotTermData>(WorkspaceLink(shared, info_));
}

void SwingFootVelocityConstraint::value(double t, ConstVectorRef x, ConstVectorRef u,
                                        TermData& data, VectorRef g) const {
  CentroidalModelCache& cache = static_cast<RobotTermData&>(data).workspace.centroidal();
  cache.update(x, u, false);
  g.head<2>() = cache.footVelocity(foot_).head<2>();
  g(2) = cache.footVelocity(foot_).z() - reference(t, cache);
}

void SwingFootVelocityConstraint::linearApproximation(double t, ConstVectorRef x, ConstVectorRef u,
                                                      TermData& data, VectorRef g, MatrixRef dg_dx,
                                                      MatrixRef dg_du) const {
  const WorkspaceLink& workspace = static_cast<RobotTermData&>(data).workspace;
  CentroidalModelCache& cache = workspace.centroidal();
  cache.update(x, u, true);
  g.head<2>() = cache.footVelocity(foot_).head<2>();
  g(2) = cache.footVelocity(foot_).z() - reference(t, cache);
  const int nx = info_.stateDim();
  dg_dx.leftCols(nx) = cache.footVelocityDx(foot_);
  dg_dx.rightCols(dg_dx.cols() - nx).setZero();
  dg_du = cache.footVelocityDu(foot_);
  if (position_gain_ > 0.0) {
    // + k dz_foot/dq: the base is a joint chain (nq = nv), so the frame Jacobian's z row.
    const int nq = info_.model->model().nq;
    KinematicsCache& kin = workspace->kinematicsAt(x.segment(6, nq));
    dg_dx.row(2).segment(6, nq) += position_gain_ * kin.jacobian(info_.foot_frames[foot_]).row(2);
  }
}

FrictionConeConstraint::FrictionConeConstraint(int force_offset, double mu, double eps)
    : force_offset_(force_offset), mu_(mu), eps_(eps) {
  if (!(mu > 0.0)) throw std::invalid_argument("teleop: friction coefficient must be > 0");
}

void FrictionConeConstraint::value(double, ConstVectorRef, ConstVectorRef u, TermData&,
                                   VectorRef g) const {
  const Eigen::Vector3d f = u.segment<3>(force_offset_);
  g(0) = mu_ * f.z() - std::sqrt(f.x() * f.x() + f.y() * f.y() + eps_ * eps_);
}

void FrictionConeConstraint::linearApproximation(double t, ConstVectorRef x, ConstVectorRef u,
                                                 TermData& data, VectorRef g, MatrixRef dg_dx,
                                                 MatrixRef dg_du) const {
  value(t, x, u, data, g);
  const Eigen::Vector3d f = u.segment<3>(force_offset_);
  const double r = std::sqrt(f.x() * f.x() + f.y() * f.y() + eps_ * eps_);
  dg_dx.setZero();
  dg_du.setZero();
  dg_du(0, force_offset_) = -f.x() / r;
  dg_du(0, force_offset_ + 1) = -f.y() / r;
  dg_du(0, force_offset_ + 2) = mu_;
}

double signedDistance(const BaseCylinder& c, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  const Eigen::Vector3d d = p - c.center;
  const double rho = std::hypot(d.x(), d.y());
  const double dr = rho - c.radius;
  const double dz = std::abs(d.z()) - c.half_height;
  const Eigen::Vector3d radial =
      rho > 1e-12 ? Eigen::Vector3d(d.x() / rho, d.y() / rho, 0.0) : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d axial(0.0, 0.0, d.z() >= 0.0 ? 1.0 : -1.0);
  if (dr > 0.0 && dz > 0.0) {
    const double dist = std::hypot(dr, dz);
    if (grad) *grad = (dr * radial + dz * axial) / dist;
    return dist;
  }
  if (dr > dz) {
    if (grad) *grad = radial;
    return dr;
  }
  if (grad) *grad = axial;
  return dz;
}

double signedDistance(const BaseBox& b, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  const Eigen::Vector3d d = p - b.center;
  const Eigen::Vector3d q = d.cwiseAbs() - b.half_extents;
  const Eigen::Vector3d sign(d.x() >= 0 ? 1.0 : -1.0, d.y() >= 0 ? 1.0 : -1.0,
                             d.z() >= 0 ? 1.0 : -1.0);
  if ((q.array() > 0.0).any()) {
    const Eigen::Vector3d outside = q.cwiseMax(0.0);
    const double dist = outside.norm();
    if (grad) *grad = sign.cwiseProduct(outside) / dist;
    return dist;
  }
  Eigen::Index axis = 0;
  const double dist = q.maxCoeff(&axis);
  if (grad) {
    grad->setZero();
    (*grad)(axis) = sign(axis);
  }
  return dist;
}

double signedDistance(const BaseObstacle& o, const Eigen::Vector3d& p, Eigen::Vector3d* grad) {
  const Eigen::Vector3d& c =
      o.kind == BaseObstacle::Kind::kCylinder ? o.cylinder.center : o.box.center;
  const bool turned = !o.rotation.isIdentity(0.0);
  const Eigen::Vector3d local = turned ? Eigen::Vector3d(c + o.rotation.transpose() * (p - c)) : p;
  Eigen::Vector3d g;
  const double d = o.kind == BaseObstacle::Kind::kCylinder ? signedDistance(o.cylinder, local, &g)
                                                           : signedDistance(o.box, local, &g);
  if (grad) *grad = turned ? Eigen::Vector3d(o.rotation * g) : g;
  return d;
}

SelfCollisionConstraint::SelfCollisionConstraint(std::shared_ptr<const SharedRobotModel> model,
                                                 int q_offset, int base_frame,
                                                 std::vector<Point> points,
                                                 std::vector<BaseObstacle> obstacles, double margin)
    : model_(std::move(model)),
      q_offset_(q_offset),
      base_frame_(base_frame),
      points_(std::move(points)),
      obstacles_(std::move(obstacles)),
      margin_(margin) {
  if (points_.empty() || obstacles_.empty()) {
    throw std::invalid_argument("teleop: SelfCollisionConstraint needs points and obstacles");
  }
}

int SelfCollisionConstraint::findObstacle(const std::string& name) const {
  for (std::size_t j = 0; j < obstacles_.size(); ++j) {
    if (obstacles_[j].name == name) return static_cast<int>(j);
  }
  return -1;
}

Eigen::Vector3d SelfCollisionConstraint::pointInBase(KinematicsCache& cache, int frame) const {
  const Transform& base = cache.placement(base_frame_);
  return base.rotation.transpose() * (cache.placement(frame).translation - base.translation);
}

std::unique_ptr<TermData> SelfCollisionConstraint::createData(SharedData* shared) const {
  return std::make_unique<RobotTermData>(WorkspaceLink(shared, model_));
}

void SelfCollisionConstraint::value(double, ConstVectorRef x, ConstVectorRef, TermData& data,
                                    VectorRef g) const {
  KinematicsCache& cache = static_cast<RobotTermData&>(data).workspace->kinematicsAt(
      x.segment(q_offset_, model_->model().nq));
  const std::size_t no = obstacles_.size();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Eigen::Vector3d p = pointInBase(cache, points_[i].frame);
    const double offset = points_[i].radius + margin_;
    for (std::size_t j = 0; j < no; ++j) {
      g(static_cast<Eigen::Index>(no * i + j)) = signedDistance(obstacles_[j], p, nullptr) - offset;
    }
  }
}

void SelfCollisionConstraint::linearApproximation(double, ConstVectorRef x, ConstVectorRef,
                                                  TermData& data, VectorRef g, MatrixRef dg_dx,
                                                  MatrixRef dg_du) const {
  const int nq = model_->model().nq;
  KinematicsCache& cache =
      static_cast<RobotTermData&>(data).workspace->kinematicsAt(x.segment(q_offset_, nq));
  dg_dx.setZero();
  dg_du.setZero();
  const Transform& base = cache.placement(base_frame_);
  const auto& J_base = cache.jacobian(base_frame_);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const int frame = points_[i].frame;
    const Eigen::Vector3d p = pointInBase(cache, frame);
    const Eigen::Vector3d r = cache.placement(frame).translation - base.translation;
    const auto& J_point = cache.jacobian(frame);
    const double offset = points_[i].radius + margin_;
    for (std::size_t j = 0; j < obstacles_.size(); ++j) {
      const auto row = static_cast<Eigen::Index>(obstacles_.size() * i + j);
      Eigen::Vector3d grad;
      g(row) = signedDistance(obstacles_[j], p, &grad) - offset;
      // dp_B/dq_k = R_B' (J_point,k - J_base,k - omega_base,k x r), as world rows then rotated.
      const Eigen::Vector3d gw = base.rotation * grad;
      for (int k = 0; k < nq; ++k) {
        const Eigen::Vector3d dr = J_point.block<3, 1>(0, k) - J_base.block<3, 1>(0, k) -
                                   J_base.block<3, 1>(3, k).cross(r);
        dg_dx(row, q_offset_ + k) = gw.dot(dr);
      }
    }
  }
}

double SelfCollisionConstraint::minClearance(ConstVectorRef x, int obstacle) const {
  if (obstacle < 0 || obstacle >= static_cast<int>(obstacles_.size())) {
    throw std::out_of_range("teleop: SelfCollisionConstraint has no obstacle " +
                            std::to_string(obstacle));
  }
  Vector g(dim());
  const std::unique_ptr<TermData> data = createData();
  value(0.0, x, Vector(), *data, g);
  double out = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    out = std::min(out, g(static_cast<Eigen::Index>(obstacles_.size() * i) + obstacle) + margin_);
  }
  return out;
}

}  // namespace tether
