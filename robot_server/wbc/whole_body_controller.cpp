#include "robot_server/wbc/whole_body_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/rotations.hpp"

namespace tether {

namespace {

constexpr double kJacobianRateStep = 1e-6;  // s, of the central difference along v

}  // namespace

WbcData::WbcData(const RobotModel& model, int num_feet) : robot(model), fd_robot(model) {
  const int nv = model.nv;
  const int nb = model.num_base_dofs;
  const int nj = nv - nb;
  const int nf = num_feet;
  const int nz = nv + 3 * nf;
  M.setZero(nv, nv);
  h.setZero(nv);
  foot_jacobian.assign(nf, Eigen::Matrix3Xd::Zero(3, nv));
  foot_bias.assign(nf, Eigen::Vector3d::Zero());
  foot_position.assign(nf, Eigen::Vector3d::Zero());
  foot_velocity.assign(nf, Eigen::Vector3d::Zero());
  ee_jacobian.setZero(3, nv);
  ee_bias.setZero();
  ee_position.setZero();
  ee_velocity.setZero();
  wrench_jacobian.setZero(6, nv);
  q_fd.setZero(model.nq);
  Jt.setZero(3, nv);
  H.setZero(nz, nz);
  g.setZero(nz);
  A.setZero(nb + 3 * nf, nz);
  b.setZero(nb + 3 * nf);
  C.setZero(5 * nf + 2 * nj, nz);
  d.setZero(5 * nf + 2 * nj);
  z.setZero(nz);
}

WholeBodyController::WholeBodyController(const RobotModel& model, WbcFeet feet, int ee_frame,
                                         WbcSettings settings, int wrench_frame)
    : model_(model),
      settings_(settings),
      feet_(std::move(feet.frames)),
      friction_coefficient_(feet.friction_coefficient),
      ee_frame_(ee_frame),
      wrench_frame_(wrench_frame < 0 ? ee_frame : wrench_frame),
      nv_(model.nv),
      nj_(model.nv - model.num_base_dofs),
      nb_(model.num_base_dofs),
      qp_(model.nv + 3 * static_cast<int>(feet_.size()),
          model.num_base_dofs + 3 * static_cast<int>(feet_.size()),
          5 * static_cast<int>(feet_.size()) + 2 * (model.nv - model.num_base_dofs),
          QpSettings{settings.qp_max_iterations, 1e-9}),
      data_(model, static_cast<int>(feet_.size())) {
  settings_.validate();
  if (model.base_type == BaseType::kFixed && !feet_.empty()) {
    throw std::invalid_argument("WholeBodyController: a fixed-base model has no feet");
  }
  if (model.base_type == BaseType::kFloating && feet_.empty()) {
    throw std::invalid_argument("WholeBodyController: a floating base needs its feet");
  }
  if (!feet_.empty() && !(friction_coefficient_ > 0.0 && std::isfinite(friction_coefficient_))) {
    throw std::invalid_argument(
        "WholeBodyController: the feet's friction_coefficient must be > 0 (got " +
        describeSetting(friction_coefficient_) + ")");
  }
  if (ee_frame_ < 0 || ee_frame_ >= model.numFrames()) {
    throw std::invalid_argument("WholeBodyController: no end-effector frame " +
                                std::to_string(ee_frame_));
  }
  if (wrench_frame_ < 0 || wrench_frame_ >= model.numFrames()) {
    throw std::invalid_argument("WholeBodyController: no external wrench frame " +
                                std::to_string(wrench_frame_));
  }
  const int nf = numFeet();
  output_.tau.setZero(nj_);
  output_.qdd.setZero(nv_);
  output_.force.setZero(3, nf);

  computeDriveGains();
}

WholeBodyController::WholeBodyController(const RobotSetup& robot, WbcSettings settings)
    : WholeBodyController(robot.model(), WbcFeet{robot.footFrames(), robot.profile().friction},
                          robot.eeFrame(), settings, robot.ftFrame()) {}

void WholeBodyController::computeDriveGains() {
  // Drive gains: per N m of effort, capped at kp <= 0.5 m / dt^2, kd <= 0.5 m / dt with m the
  // joint's effective inertia at the nominal pose, 1 / (M^-1)_jj (an explicit PD at the drive's
  // rate is otherwise unstable on the wrist's small inertia).
  crba(model_, data_.robot, model_.nominal_configuration);
  const Eigen::MatrixXd M_nominal = data_.robot.mass_matrix.selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXd M_inverse = M_nominal.inverse();
  const double dt = 1.0 / settings_.drive_rate_hz;
  drive_kp_.setZero(nj_);
  drive_kd_.setZero(nj_);
  damping_kd_.setZero(nj_);
  tau_max_.setZero(nj_);
  for (int j = 0; j < nj_; ++j) {
    const double effort = model_.joint_limits[j].effort;
    const double inertia = 1.0 / M_inverse(nb_ + j, nb_ + j);
    drive_kp_(j) = std::min(settings_.drive_kp_per_effort * effort, 0.5 * inertia / (dt * dt));
    drive_kd_(j) = std::min(settings_.drive_kd_per_effort * effort, 0.5 * inertia / dt);
    damping_kd_(j) = std::min(settings_.damping_kd_per_effort * effort, 0.5 * inertia / dt);
    tau_max_(j) = settings_.torque_limit_fraction * effort;
  }
}

WbcReference WholeBodyController::makeReference(const Eigen::VectorXd& q0) const {
  WbcReference r;
  r.q = q0;
  r.v.setZero(nv_);
  r.stance.assign(feet_.size(), true);
  r.force.setZero(3, numFeet());
  r.foot_position.setZero(3, numFeet());
  r.foot_velocity.setZero(3, numFeet());
  r.foot_acceleration.setZero(3, numFeet());
  return r;
}

void WholeBodyController::setExternalWrench(const Eigen::Vector3d& force_world,
                                            const Eigen::Vector3d& torque_world) {
  if (!settings_.external_wrench) return;
  if (!force_world.allFinite() || !torque_world.allFinite()) return;
  Eigen::Matrix<double, 6, 1> sample;
  sample.head<3>() = force_world;
  sample.tail<3>() = torque_world;
  const double f = sample.head<3>().norm(), t = sample.tail<3>().norm();
  if (f > settings_.external_force_limit) sample.head<3>() *= settings_.external_force_limit / f;
  if (t > settings_.external_torque_limit) sample.tail<3>() *= settings_.external_torque_limit / t;
  if (!have_external_wrench_) {
    external_wrench_ = sample;
    have_external_wrench_ = true;
    return;
  }
  // First order at the tick period: y += (1 - exp(-2 pi f_c dt)) (x - y).
  const double alpha =
      1.0 - std::exp(-2.0 * M_PI * settings_.external_wrench_cutoff_hz / settings_.rate_hz);
  external_wrench_ += alpha * (sample - external_wrench_);
}

void WholeBodyController::resetExternalWrench() {
  external_wrench_.setZero();
  have_external_wrench_ = false;
}

void WholeBodyController::kinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  crba(model_, data_.robot, q);
  data_.M = data_.robot.mass_matrix.selfadjointView<Eigen::Upper>();
  data_.h = nonLinearEffects(model_, data_.robot, q,
                             v);  // leaves the forward kinematics at q in data_.robot
  updateFramePlacements(model_, data_.robot);
  for (int k = 0; k < numFeet(); ++k) {
    data_.foot_jacobian[k] = frameJacobian(model_, data_.robot, feet_[k]).topRows<3>();
    data_.foot_position[k] = data_.robot.frame_placement[feet_[k]].translation;
    data_.foot_velocity[k].noalias() = data_.foot_jacobian[k] * v;
  }
  data_.ee_jacobian = frameJacobian(model_, data_.robot, ee_frame_).topRows<3>();
  data_.ee_position = data_.robot.frame_placement[ee_frame_].translation;
  data_.ee_velocity.noalias() = data_.ee_jacobian * v;
  if (settings_.external_wrench) {
    // The known external generalized force J_s^T W_ext joins the bias: h <- h - J_s^T W_ext.
    data_.wrench_jacobian = frameJacobian(model_, data_.robot, wrench_frame_);
    data_.h.noalias() -= data_.wrench_jacobian.transpose() * external_wrench_;
  }

  // Jd v = d/ds [J(q + s v) v] at s = 0, central difference.
  for (int k = 0; k < numFeet(); ++k) data_.foot_bias[k].setZero();
  data_.ee_bias.setZero();
  for (const double sign : {1.0, -1.0}) {
    data_.q_fd = q + (sign * kJacobianRateStep) * v;
    forwardKinematics(model_, data_.fd_robot, data_.q_fd);
    updateFramePlacements(model_, data_.fd_robot);
    const double scale = sign / (2.0 * kJacobianRateStep);
    for (int k = 0; k < numFeet(); ++k) {
      data_.Jt = frameJacobian(model_, data_.fd_robot, feet_[k]).topRows<3>();
      data_.foot_bias[k].noalias() += scale * (data_.Jt * v);
    }
    data_.Jt = frameJacobian(model_, data_.fd_robot, ee_frame_).topRows<3>();
    data_.ee_bias.noalias() += scale * (data_.Jt * v);
  }
}

WholeBodyController::QpShape WholeBodyController::qpShape(const WbcReference& r) const {
  int num_stance = 0;
  for (int k = 0; k < numFeet(); ++k) num_stance += r.stance[k] ? 1 : 0;
  return {nv_ + 3 * num_stance, nb_ + 3 * num_stance, 5 * num_stance + 2 * nj_};
}

void WholeBodyController::initializeQp(const QpShape& shape) {
  auto H = data_.H.topLeftCorner(shape.nz, shape.nz);
  H.setZero();
  data_.g.head(shape.nz).setZero();
  H.diagonal().setConstant(settings_.regularization);
  data_.A.topLeftCorner(shape.me, shape.nz).setZero();
  data_.C.topLeftCorner(shape.mi, shape.nz).setZero();
}

void WholeBodyController::formulatePostureTask(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                               const WbcReference& r, const QpShape& shape) {
  const WbcSettings& s = settings_;
  auto H = data_.H.topLeftCorner(shape.nz, shape.nz);
  auto g = data_.g.head(shape.nz);
  // Base and joint acceleration tasks: w |qdd_i - a_i*|^2 -> H_ii += 2w, g_i -= 2w a_i*.
  for (int i = 0; i < nv_; ++i) {
    const bool base = i < nb_;
    double error = r.q(i) - q(i);
    if (base && i >= 3) error = wrapAngle(error);
    const double kp = base ? s.base_kp : s.joint_kp;
    const double kd = base ? s.base_kd : s.joint_kd;
    const double w = base ? s.base_weight : s.joint_weight;
    const double a_star = kp * error + kd * (r.v(i) - v(i));
    H(i, i) += 2.0 * w;
    g(i) -= 2.0 * w * a_star;
  }
}

void WholeBodyController::formulateEndEffectorTask(const WbcReference& r, const QpShape& shape) {
  const WbcSettings& s = settings_;
  if (!r.ee_task || !(s.ee_weight > 0.0)) return;
  auto H = data_.H.topLeftCorner(shape.nz, shape.nz);
  auto g = data_.g.head(shape.nz);
  // w |J qdd + Jd v - a*|^2.
  const Eigen::Vector3d a_star = s.ee_kp * (r.ee_position - data_.ee_position) +
                                 s.ee_kd * (r.ee_velocity - data_.ee_velocity) - data_.ee_bias;
  H.topLeftCorner(nv_, nv_).noalias() +=
      (2.0 * s.ee_weight) * data_.ee_jacobian.transpose() * data_.ee_jacobian;
  g.head(nv_).noalias() -= (2.0 * s.ee_weight) * data_.ee_jacobian.transpose() * a_star;
}

void WholeBodyController::formulateSwingLegTask(const WbcReference& r, const QpShape& shape) {
  const WbcSettings& s = settings_;
  auto H = data_.H.topLeftCorner(shape.nz, shape.nz);
  auto g = data_.g.head(shape.nz);
  // Swing feet: track the reference (its feedforward acceleration included), no force.
  for (int k = 0; k < numFeet(); ++k) {
    if (r.stance[k] || s.swing_weight <= 0.0) continue;
    const Eigen::Vector3d a_star = r.foot_acceleration.col(k) +
                                   s.swing_kp * (r.foot_position.col(k) - data_.foot_position[k]) +
                                   s.swing_kd * (r.foot_velocity.col(k) - data_.foot_velocity[k]) -
                                   data_.foot_bias[k];
    H.topLeftCorner(nv_, nv_).noalias() +=
        (2.0 * s.swing_weight) * data_.foot_jacobian[k].transpose() * data_.foot_jacobian[k];
    g.head(nv_).noalias() -= (2.0 * s.swing_weight) * data_.foot_jacobian[k].transpose() * a_star;
  }
}

void WholeBodyController::formulateContactForceTask(const WbcReference& r, const QpShape& shape) {
  const double w = settings_.force_weight;
  auto H = data_.H.topLeftCorner(shape.nz, shape.nz);
  auto g = data_.g.head(shape.nz);
  // w_f |f_c - f_ref|^2 on the stance feet's forces.
  int column = nv_;
  for (int k = 0; k < numFeet(); ++k) {
    if (!r.stance[k]) continue;
    for (int i = 0; i < 3; ++i) {
      H(column + i, column + i) += 2.0 * w;
      g(column + i) -= 2.0 * w * r.force(i, k);
    }
    column += 3;
  }
}

void WholeBodyController::formulateFloatingBaseEomTask(const WbcReference& r,
                                                       const QpShape& shape) {
  if (nb_ == 0) return;
  auto A = data_.A.topLeftCorner(shape.me, shape.nz);
  // M_b qdd - J_c,b^T f = -h_b (h holds -J_s^T W_ext).
  A.topLeftCorner(nb_, nv_) = data_.M.topRows(nb_);
  data_.b.head(nb_) = -data_.h.head(nb_);
  int column = nv_;
  for (int k = 0; k < numFeet(); ++k) {
    if (!r.stance[k]) continue;
    A.block(0, column, nb_, 3) = -data_.foot_jacobian[k].leftCols(nb_).transpose();
    column += 3;
  }
}

void WholeBodyController::formulateStanceFootTask(const WbcReference& r, const QpShape& shape) {
  auto A = data_.A.topLeftCorner(shape.me, shape.nz);
  auto b = data_.b.head(shape.me);
  // Stance foot: J qdd = -Jd v - k_st v_foot.
  int row = nb_;
  for (int k = 0; k < numFeet(); ++k) {
    if (!r.stance[k]) continue;
    A.block(row, 0, 3, nv_) = data_.foot_jacobian[k];
    b.segment<3>(row) = -data_.foot_bias[k] - settings_.stance_foot_kd * data_.foot_velocity[k];
    row += 3;
  }
}

void WholeBodyController::formulateTorqueLimitTask(const WbcReference& r, const QpShape& shape) {
  auto C = data_.C.topLeftCorner(shape.mi, shape.nz);
  auto d = data_.d.head(shape.mi);
  // tau = M_j qdd + h_j - J_c,j^T f within +-tau_max:
  //   -M_j qdd + J_c,j^T f >= h_j - tau_max  and  M_j qdd - J_c,j^T f >= -tau_max - h_j.
  C.topLeftCorner(nj_, nv_) = -data_.M.bottomRows(nj_);
  C.block(nj_, 0, nj_, nv_) = data_.M.bottomRows(nj_);
  d.head(nj_) = data_.h.tail(nj_) - tau_max_;
  d.segment(nj_, nj_) = -tau_max_ - data_.h.tail(nj_);
  int column = nv_;
  for (int k = 0; k < numFeet(); ++k) {
    if (!r.stance[k]) continue;
    const auto& J = data_.foot_jacobian[k];
    C.block(0, column, nj_, 3) = J.rightCols(nj_).transpose();
    C.block(nj_, column, nj_, 3) = -J.rightCols(nj_).transpose();
    column += 3;
  }
}

void WholeBodyController::formulateFrictionConeTask(const WbcReference& r, const QpShape& shape) {
  auto C = data_.C.topLeftCorner(shape.mi, shape.nz);
  auto d = data_.d.head(shape.mi);
  // Minimum normal force and the friction pyramid mu_p f_z >= |f_x|, |f_y| inside the cone.
  const double mu = friction_coefficient_ / std::sqrt(2.0);
  int column = nv_;
  int row = 2 * nj_;
  for (int k = 0; k < numFeet(); ++k) {
    if (!r.stance[k]) continue;
    C(row, column + 2) = 1.0;
    d(row) = settings_.min_normal_force;
    C(row + 1, column + 2) = mu;
    C(row + 1, column) = -1.0;
    C(row + 2, column + 2) = mu;
    C(row + 2, column) = 1.0;
    C(row + 3, column + 2) = mu;
    C(row + 3, column + 1) = -1.0;
    C(row + 4, column + 2) = mu;
    C(row + 4, column + 1) = 1.0;
    d.segment<4>(row + 1).setZero();
    row += 5;
    column += 3;
  }
}

bool WholeBodyController::solveQp(const QpShape& shape) {
  const auto H = data_.H.topLeftCorner(shape.nz, shape.nz);
  const auto g = data_.g.head(shape.nz);
  const auto A = data_.A.topLeftCorner(shape.me, shape.nz);
  const auto b = data_.b.head(shape.me);
  const auto C = data_.C.topLeftCorner(shape.mi, shape.nz);
  const auto d = data_.d.head(shape.mi);
  auto z = data_.z.head(shape.nz);
  const auto start = std::chrono::steady_clock::now();
  output_.constrained = true;
  output_.status = qp_.solve(H, g, A, b, C, d, z);
  if (output_.status != QpStatus::kSolved) {
    // Any dynamically consistent solution beats none: drop the inequalities and saturate below.
    output_.constrained = false;
    output_.status = qp_.solve(H, g, A, b, C.topRows(0), d.head(0), z);
  }
  output_.qp_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  output_.qp_iterations = qp_.iterations();
  return output_.status == QpStatus::kSolved;
}

void WholeBodyController::recoverTorques(const WbcReference& r, const QpShape& shape) {
  const auto z = data_.z.head(shape.nz);
  // tau = M_j qdd + h_j - J_c,j^T f_c (h holds -J_s^T W_ext), saturated.
  output_.qdd = z.head(nv_);
  output_.tau.noalias() = data_.M.bottomRows(nj_) * output_.qdd;
  output_.tau += data_.h.tail(nj_);
  int column = nv_;
  for (int k = 0; k < numFeet(); ++k) {
    if (!r.stance[k]) {
      output_.force.col(k).setZero();
      continue;
    }
    output_.force.col(k) = z.segment<3>(column);
    output_.tau.noalias() -=
        data_.foot_jacobian[k].rightCols(nj_).transpose() * output_.force.col(k);
    column += 3;
  }
  output_.tau = output_.tau.cwiseMax(-tau_max_).cwiseMin(tau_max_);
}

const WbcOutput& WholeBodyController::compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                              const WbcReference& r) {
  kinematics(q, v);
  const QpShape shape = qpShape(r);
  initializeQp(shape);
  formulatePostureTask(q, v, r, shape);
  formulateEndEffectorTask(r, shape);
  formulateSwingLegTask(r, shape);
  formulateContactForceTask(r, shape);
  formulateFloatingBaseEomTask(r, shape);
  formulateStanceFootTask(r, shape);
  formulateTorqueLimitTask(r, shape);
  formulateFrictionConeTask(r, shape);
  if (solveQp(shape)) {
    recoverTorques(r, shape);
  } else {
    output_.tau.setZero();
    output_.qdd.setZero();
    output_.force.setZero();
  }
  return output_;
}

}  // namespace tether
