#include "robot_server/teleop/centroidal_model.hpp"

#include <stdexcept>
#include <utility>
#include <vector>

#include "common/rotations.hpp"
#include "robot_server/teleop/robot_workspace.hpp"

namespace tether {

CentroidalModelInfo CentroidalModelInfo::create(std::shared_ptr<const SharedRobotModel> model,
                                                const std::vector<std::string>& foot_names) {
  if (!model || model->model().base_type != BaseType::kFloating) {
    throw std::invalid_argument("teleop: the centroidal model needs a floating-base robot model");
  }
  CentroidalModelInfo info;
  info.model = std::move(model);
  const RobotModel& m = info.model->model();
  const int n = static_cast<int>(foot_names.size());
  if (n < 2 || n > kMaxFeet) {
    throw std::invalid_argument("teleop: the centroidal model needs 2 to " +
                                std::to_string(kMaxFeet) + " feet, not " + std::to_string(n));
  }
  info.num_feet = n;
  for (const std::string& foot : foot_names) info.foot_frames.push_back(m.frameIndex(foot));
  info.num_joints = m.nq - 6;
  info.mass = m.totalMass();
  return info;
}

void centroidalMomentumConfigurationDerivative(const RobotModel& model, RobotData& data,
                                               ConstVectorRef v, Eigen::Ref<Matrix> out) {
  const int n = model.numBodies();
  // Body velocities V_i and composite momenta H_i = sum over the subtree of I_b V_b.
  for (int i = 0; i < n; ++i) {
    const int p = model.parent[i];
    const Vector6T<double> joint = data.motion_subspace[i] * v(i);
    data.body_velocity[i] = p < 0 ? joint : Vector6T<double>(data.body_velocity[p] + joint);
    data.body_force[i] = data.body_inertia[i].apply(data.body_velocity[i]);
  }
  for (int i = n - 1; i >= 0; --i) {
    const int p = model.parent[i];
    if (p >= 0) data.body_force[p] += data.body_force[i];
  }
  // Moving q_k moves its subtree rigidly by S_k: dH_O/dq_k = S_k x* H_k - I^c_k (S_k x V_k).
  // h_com = (H_lin, H_ang - com x H_lin), and dcom/dq_k is the CoM Jacobian's column k.
  const Vector6T<double>& H_total = data.body_force[0];
  const Eigen::Vector3d H_lin = H_total.tail<3>();
  for (int k = 0; k < n; ++k) {
    const Vector6T<double>& S = data.motion_subspace[k];
    const Vector6T<double> dH =
        forceCross(S, data.body_force[k]) -
        data.composite_inertia[k].apply(motionCross(S, data.body_velocity[k]));
    const Eigen::Vector3d dcom = data.com_jacobian.col(k);
    out.block<3, 1>(0, k) = dH.tail<3>();
    out.block<3, 1>(3, k) = dH.head<3>() - dcom.cross(H_lin) - data.com.cross(dH.tail<3>());
  }
}

CentroidalModelCache::CentroidalModelCache(const CentroidalModelInfo& info)
    : info_(info),
      model_(info.model->model()),
      data_(model_),
      nx_(info.stateDim()),
      nu_(info.inputDim()),
      nj_(info.num_joints),
      nv_(model_.nv),
      x_(Vector::Zero(nx_)),
      u_(Vector::Zero(nu_)),
      q_(Vector::Zero(nv_)),
      v_(Vector::Zero(nv_)),
      foot_velocity_(Eigen::Matrix3Xd::Zero(3, info.num_feet)),
      dAv_dq_(Matrix::Zero(6, nv_)),
      dh_dot_dx_(Matrix::Zero(6, nx_)),
      dh_dot_du_(Matrix::Zero(6, nu_)),
      dv_b_dx_(Matrix::Zero(6, nx_)),
      dv_b_du_(Matrix::Zero(6, nu_)),
      df_vel_dx_(Matrix::Zero(3 * info.num_feet, nx_)),
      df_vel_du_(Matrix::Zero(3 * info.num_feet, nu_)),
      Ab_inv_(Matrix::Zero(6, 6)),
      lever_jacobian_(Matrix::Zero(3, nv_)) {}

Eigen::Vector3d CentroidalModelCache::footPosition(int foot) const {
  return data_.frame_placement[info_.foot_frames[foot]].translation;
}

void CentroidalModelCache::update(ConstVectorRef x, ConstVectorRef u, bool derivatives) {
  const bool same = has_values_ && x.head(nx_) == x_ && u == u_;
  if (!same) {
    x_ = x.head(nx_);
    u_ = u;
    has_derivatives_ = false;
    computeValues(x_, u_);
    has_values_ = true;
  }
  if (derivatives && !has_derivatives_) {
    computeDerivatives(u_);
    has_derivatives_ = true;
  }
}

void CentroidalModelCache::computeValues(ConstVectorRef x, ConstVectorRef u) {
  q_ = x.segment(6, nv_);
  ccrba(model_, data_, q_, data_.zero_nv);
  updateFramePlacements(model_, data_);
  const auto& A = data_.centroidal_momentum_matrix;
  lu_.compute(A.leftCols<6>());
  const Eigen::Matrix<double, 6, 1> rhs = x.head<6>() - A.rightCols(nj_) * u.tail(nj_);
  v_b_ = lu_.solve(rhs);
  v_.head<6>() = v_b_;
  v_.tail(nj_) = u.tail(nj_);
  h_dot_.head<3>() = info_.mass * model_.gravity_world;
  h_dot_.tail<3>().setZero();
  for (int i = 0; i < info_.num_feet; ++i) {
    const Eigen::Vector3d f = u.segment<3>(3 * i);
    h_dot_.head<3>() += f;
    h_dot_.tail<3>() += (footPosition(i) - data_.com).cross(f);
    const auto& J = frameJacobian(model_, data_, info_.foot_frames[i]);
    foot_velocity_.col(i).noalias() = J.topRows<3>() * v_;
  }
}

void CentroidalModelCache::computeDerivatives(ConstVectorRef u) {
  const auto& A = data_.centroidal_momentum_matrix;
  centroidalMomentumConfigurationDerivative(model_, data_, v_, dAv_dq_);
  Ab_inv_ = lu_.inverse();
  // dq_b/dt: A_b dv_b + d(A v)/dq dq + A_j dv_j = dh.
  dv_b_dx_.leftCols<6>() = Ab_inv_;
  dv_b_dx_.rightCols(nv_).noalias() = -Ab_inv_ * dAv_dq_;
  dv_b_du_.leftCols(3 * info_.num_feet).setZero();
  dv_b_du_.rightCols(nj_).noalias() = -Ab_inv_ * A.rightCols(nj_);
  // dh_com/dt: the torque of f_i about the CoM.
  dh_dot_dx_.setZero();
  dh_dot_du_.setZero();
  for (int i = 0; i < info_.num_feet; ++i) {
    const Eigen::Vector3d f = u.segment<3>(3 * i);
    const auto& J = data_.frame_jacobian[info_.foot_frames[i]];
    lever_jacobian_ = J.topRows<3>() - data_.com_jacobian;
    dh_dot_dx_.block(3, 6, 3, nv_).noalias() -= skew(f) * lever_jacobian_;
    dh_dot_du_.block<3, 3>(0, 3 * i).setIdentity();
    dh_dot_du_.block<3, 3>(3, 3 * i) = skew(Eigen::Vector3d(footPosition(i) - data_.com));
  }
  // Foot velocities J_p(q) v: through v_b, through v_j, and d(J_p v)/dq at fixed v.
  for (int i = 0; i < info_.num_feet; ++i) {
    const int frame = info_.foot_frames[i];
    const auto Jp = data_.frame_jacobian[frame].topRows<3>();
    auto dx = df_vel_dx_.middleRows(3 * i, 3);
    auto du = df_vel_du_.middleRows(3 * i, 3);
    dx.noalias() = Jp.leftCols<6>() * dv_b_dx_;
    du.noalias() = Jp.leftCols<6>() * dv_b_du_;
    du.rightCols(nj_) += Jp.rightCols(nj_);
    const int body = model_.frames[frame].body;
    const Eigen::Vector3d p = footPosition(i);
    Vector6T<double> V = Vector6T<double>::Zero();
    for (const int j : model_.supports[body]) V += data_.motion_subspace[j] * v_(j);
    const Eigen::Vector3d omega = V.head<3>();
    for (const int k : model_.supports[body]) {
      // Body velocity of k (its supports' joints), then the change of the point's velocity.
      Vector6T<double> V_k = Vector6T<double>::Zero();
      for (const int j : model_.supports[k]) V_k += data_.motion_subspace[j] * v_(j);
      const Vector6T<double>& S = data_.motion_subspace[k];
      const Vector6T<double> dV = motionCross(S, Vector6T<double>(V - V_k));
      const Eigen::Vector3d dp = S.tail<3>() + S.head<3>().cross(p);
      dx.col(6 + k) += dV.tail<3>() + dV.head<3>().cross(p) + omega.cross(dp);
    }
  }
}

std::unique_ptr<SystemData> CentroidalSystem::createData(SharedData* shared) const {
  return std::make_unique<RobotSystemData>(WorkspaceLink(shared, info_));
}

void CentroidalSystem::flow(double, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                            VectorRef dxdt) const {
  CentroidalModelCache& cache = static_cast<RobotSystemData*>(data)->workspace.centroidal();
  cache.update(x, u, false);
  const int nj = info_.num_joints;
  dxdt.head<6>() = cache.momentumRate();
  dxdt.segment<6>(6) = cache.baseVelocity();
  dxdt.tail(nj) = u.tail(nj);
}

void CentroidalSystem::linearize(double t, ConstVectorRef x, ConstVectorRef u, SystemData* data,
                                 VectorRef dxdt, MatrixRef A, MatrixRef B) const {
  flow(t, x, u, data, dxdt);
  CentroidalModelCache& cache = static_cast<RobotSystemData*>(data)->workspace.centroidal();
  cache.update(x, u, true);
  const int nj = info_.num_joints;
  A.topRows<6>() = cache.momentumRateDx();
  A.middleRows<6>(6) = cache.baseVelocityDx();
  A.bottomRows(nj).setZero();
  B.topRows<6>() = cache.momentumRateDu();
  B.middleRows<6>(6) = cache.baseVelocityDu();
  B.bottomRows(nj).setZero();
  B.bottomRightCorner(nj, nj).setIdentity();
}

}  // namespace tether
