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
      data_(model),
      fd_data_(model),
      qp_(model.nv + 3 * static_cast<int>(feet_.size()),
          model.num_base_dofs + 3 * static_cast<int>(feet_.size()),
          5 * static_cast<int>(feet_.size()) + 2 * (model.nv - model.num_base_dofs),
          QpSettings{settings.qp_max_iterations, 1e-9}) {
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
  const int nz = nv_ + 3 * nf;
  M_.setZero(nv_, nv_);
  h_.setZero(nv_);
  foot_jacobian_.assign(nf, Eigen::Matrix3Xd::Zero(3, nv_));
  foot_bias_.assign(nf, Eigen::Vector3d::Zero());
  foot_position_.assign(nf, Eigen::Vector3d::Zero());
  foot_velocity_.assign(nf, Eigen::Vector3d::Zero());
  ee_jacobian_.setZero(3, nv_);
  ee_bias_.setZero();
  ee_position_.setZero();
  ee_velocity_.setZero();
  wrench_jacobian_.setZero(6, nv_);
  q_fd_.setZero(model.nq);
  H_.setZero(nz, nz);
  g_.setZero(nz);
  A_.setZero(nb_ + 3 * nf, nz);
  b_.setZero(nb_ + 3 * nf);
  C_.setZero(5 * nf + 2 * nj_, nz);
  d_.setZero(5 * nf + 2 * nj_);
  z_.setZero(nz);
  Jt_.setZero(3, nv_);
  output_.tau.setZero(nj_);
  output_.qdd.setZero(nv_);
  output_.force.setZero(3, nf);

  // Drive gains: per N m of effort, capped at kp <= 0.5 m / dt^2, kd <= 0.5 m / dt with m the
  // joint's effective inertia at the nominal pose, 1 / (M^-1)_jj (an explicit PD at the drive's
  // rate is otherwise unstable on the wrist's small inertia).
  crba(model_, data_, model_.nominal_configuration);
  const Eigen::MatrixXd M_nominal = data_.mass_matrix.selfadjointView<Eigen::Upper>();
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
  crba(model_, data_, q);
  M_ = data_.mass_matrix.selfadjointView<Eigen::Upper>();
  h_ = nonLinearEffects(model_, data_, q, v);  // leaves the forward kinematics at q in data_
  updateFramePlacements(model_, data_);
  for (int k = 0; k < numFeet(); ++k) {
    foot_jacobian_[k] = frameJacobian(model_, data_, feet_[k]).topRows<3>();
    foot_position_[k] = data_.frame_placement[feet_[k]].translation;
    foot_velocity_[k].noalias() = foot_jacobian_[k] * v;
  }
  ee_jacobian_ = frameJacobian(model_, data_, ee_frame_).topRows<3>();
  ee_position_ = data_.frame_placement[ee_frame_].translation;
  ee_velocity_.noalias() = ee_jacobian_ * v;
  if (settings_.external_wrench) {
    // The known external generalized force J_s^T W_ext joins the bias: h <- h - J_s^T W_ext.
    wrench_jacobian_ = frameJacobian(model_, data_, wrench_frame_);
    h_.noalias() -= wrench_jacobian_.transpose() * external_wrench_;
  }

  // Jd v = d/ds [J(q + s v) v] at s = 0, central difference.
  for (int k = 0; k < numFeet(); ++k) foot_bias_[k].setZero();
  ee_bias_.setZero();
  for (const double sign : {1.0, -1.0}) {
    q_fd_ = q + (sign * kJacobianRateStep) * v;
    forwardKinematics(model_, fd_data_, q_fd_);
    updateFramePlacements(model_, fd_data_);
    const double scale = sign / (2.0 * kJacobianRateStep);
    for (int k = 0; k < numFeet(); ++k) {
      Jt_ = frameJacobian(model_, fd_data_, feet_[k]).topRows<3>();
      foot_bias_[k].noalias() += scale * (Jt_ * v);
    }
    Jt_ = frameJacobian(model_, fd_data_, ee_frame_).topRows<3>();
    ee_bias_.noalias() += scale * (Jt_ * v);
  }
}

const WbcOutput& WholeBodyController::compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                              const WbcReference& r) {
  kinematics(q, v);
  const WbcSettings& s = settings_;
  const int nf = numFeet();
  int num_stance = 0;
  for (int k = 0; k < nf; ++k) num_stance += r.stance[k] ? 1 : 0;
  const int nz = nv_ + 3 * num_stance;
  const int me = nb_ + 3 * num_stance;
  const int mi = 5 * num_stance + 2 * nj_;

  auto H = H_.topLeftCorner(nz, nz);
  auto g = g_.head(nz);
  H.setZero();
  g.setZero();
  H.diagonal().setConstant(s.regularization);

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
  // End-effector: w |J qdd + Jd v - a*|^2.
  if (r.ee_task && s.ee_weight > 0.0) {
    const Eigen::Vector3d a_star = s.ee_kp * (r.ee_position - ee_position_) +
                                   s.ee_kd * (r.ee_velocity - ee_velocity_) - ee_bias_;
    H.topLeftCorner(nv_, nv_).noalias() +=
        (2.0 * s.ee_weight) * ee_jacobian_.transpose() * ee_jacobian_;
    g.head(nv_).noalias() -= (2.0 * s.ee_weight) * ee_jacobian_.transpose() * a_star;
  }
  // Swing feet: track the reference, no force.
  for (int k = 0; k < nf; ++k) {
    if (r.stance[k] || s.swing_weight <= 0.0) continue;
    const Eigen::Vector3d a_star =
        r.foot_acceleration.col(k) + s.swing_kp * (r.foot_position.col(k) - foot_position_[k]) +
        s.swing_kd * (r.foot_velocity.col(k) - foot_velocity_[k]) - foot_bias_[k];
    H.topLeftCorner(nv_, nv_).noalias() +=
        (2.0 * s.swing_weight) * foot_jacobian_[k].transpose() * foot_jacobian_[k];
    g.head(nv_).noalias() -= (2.0 * s.swing_weight) * foot_jacobian_[k].transpose() * a_star;
  }

  auto A = A_.topLeftCorner(me, nz);
  auto b = b_.head(me);
  auto C = C_.topLeftCorner(mi, nz);
  auto d = d_.head(mi);
  A.setZero();
  C.setZero();
  // Floating-base rows: M_b qdd - J_c,b^T f = -h_b (h holds -J_s^T W_ext).
  if (nb_ > 0) {
    A.topLeftCorner(nb_, nv_) = M_.topRows(nb_);
    b.head(nb_) = -h_.head(nb_);
  }
  // Torque rows: tau = M_j qdd + h_j - J_c,j^T f within +-tau_max:
  //   -M_j qdd + J_c,j^T f >= h_j - tau_max  and  M_j qdd - J_c,j^T f >= -tau_max - h_j.
  C.topLeftCorner(nj_, nv_) = -M_.bottomRows(nj_);
  C.block(nj_, 0, nj_, nv_) = M_.bottomRows(nj_);
  d.head(nj_) = h_.tail(nj_) - tau_max_;
  d.segment(nj_, nj_) = -tau_max_ - h_.tail(nj_);
  int column = nv_;
  int eq_row = nb_;
  int in_row = 2 * nj_;
  const double mu = friction_coefficient_ / std::sqrt(2.0);
  for (int k = 0; k < nf; ++k) {
    if (!r.stance[k]) continue;
    const auto& J = foot_jacobian_[k];
    if (nb_ > 0) A.block(0, column, nb_, 3) = -J.leftCols(nb_).transpose();
    C.block(0, column, nj_, 3) = J.rightCols(nj_).transpose();
    C.block(nj_, column, nj_, 3) = -J.rightCols(nj_).transpose();
    // Stance foot: J qdd = -Jd v - k_st v_foot.
    A.block(eq_row, 0, 3, nv_) = J;
    b.segment<3>(eq_row) = -foot_bias_[k] - s.stance_foot_kd * foot_velocity_[k];
    eq_row += 3;
    // Friction pyramid and minimum normal force.
    C(in_row, column + 2) = 1.0;
    d(in_row) = s.min_normal_force;
    C(in_row + 1, column + 2) = mu;
    C(in_row + 1, column) = -1.0;
    C(in_row + 2, column + 2) = mu;
    C(in_row + 2, column) = 1.0;
    C(in_row + 3, column + 2) = mu;
    C(in_row + 3, column + 1) = -1.0;
    C(in_row + 4, column + 2) = mu;
    C(in_row + 4, column + 1) = 1.0;
    d.segment<4>(in_row + 1).setZero();
    in_row += 5;
    // Force task.
    for (int i = 0; i < 3; ++i) {
      H(column + i, column + i) += 2.0 * s.force_weight;
      g(column + i) -= 2.0 * s.force_weight * r.force(i, k);
    }
    column += 3;
  }

  auto z = z_.head(nz);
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
  if (output_.status != QpStatus::kSolved) {
    output_.tau.setZero();
    output_.qdd.setZero();
    output_.force.setZero();
    return output_;
  }

  output_.qdd = z.head(nv_);
  output_.tau.noalias() = M_.bottomRows(nj_) * output_.qdd;
  output_.tau += h_.tail(nj_);
  column = nv_;
  for (int k = 0; k < nf; ++k) {
    if (!r.stance[k]) {
      output_.force.col(k).setZero();
      continue;
    }
    output_.force.col(k) = z.segment<3>(column);
    output_.tau.noalias() -= foot_jacobian_[k].rightCols(nj_).transpose() * output_.force.col(k);
    column += 3;
  }
  output_.tau = output_.tau.cwiseMax(-tau_max_).cwiseMin(tau_max_);
  return output_;
}

}  // namespace tether
