#include "robot_server/wbc/policy_reference.hpp"

#include <spdlog/spdlog.h>

#include "common/model/kinematics.hpp"

namespace tether {

PolicyReference::PolicyReference(const TeleopOcp& ocp, const LeggedOcp* legged,
                                 WbcReference initial, double dt)
    : ocp_(ocp),
      legged_(legged),
      model_(ocp.model->model()),
      nj_(model_.nv - model_.num_base_dofs),
      dt_(dt),
      data_(model_),
      reference_(std::move(initial)),
      x_bar_(Vector::Zero(ocp.layout.stateDim())),
      u_bar_(Vector::Zero(ocp.problem->dynamics().inputDim())),
      joint_offset_(Vector::Zero(nj_)) {
  was_stance_.fill(true);
  if (legged_ != nullptr) {
    centroidal_ = std::make_unique<CentroidalModelCache>(legged_->info);
    num_feet_ = legged_->info.num_feet;
  }
}

bool PolicyReference::fromPolicy(const FeedbackPolicy& policy, const PolicyPoint& at, double t,
                                 ConstVectorRef u, const Eigen::Matrix3Xd& feet) {
  policy.nominalState(at, x_bar_);
  policy.nominalInput(at, u_bar_);
  if (!u.allFinite() || !x_bar_.allFinite()) return false;
  const auto v_j = u.tail(nj_);
  joint_offset_ += dt_ * (v_j - u_bar_.tail(nj_));
  reference_.ee_task = true;
  if (legged_ != nullptr) {
    legReference(t, u, feet);
  } else {
    reference_.q = x_bar_.head(nj_) + joint_offset_;
  }
  reference_.v.tail(nj_) = v_j;
  endEffectorReference();
  if (have_posture_) {
    have_posture_ = false;
    spdlog::info("robot_server: the MPC's policy is back (id {})", policy.id());
  }
  return true;
}

void PolicyReference::legReference(double t, ConstVectorRef u, const Eigen::Matrix3Xd& feet) {
  const int nb = model_.num_base_dofs;
  const int q_offset = ocp_.q_offset;  // 6: after h_com
  reference_.q.head(nb) = x_bar_.segment(q_offset, nb);
  reference_.q.tail(nj_) = x_bar_.segment(q_offset + nb, nj_) + joint_offset_;
  centroidal_->update(x_bar_, u, false);
  reference_.v.head(nb) = centroidal_->baseVelocity();
  if (legged_->walk) {
    walkingFeet(t, u);
    return;
  }
  // Stance feet carry the policy's forces; a swing foot steps in place along the schedule's
  // height profile, from where it lifted off back to its foothold.
  const GaitSchedule& gait = legged_->gait();
  for (int k = 0; k < num_feet_; ++k) {
    const bool stance = gait.inContact(k, t);
    if (!stance && was_stance_[k]) {
      liftoff_[k] = feet.col(k);
      if (!have_foothold_[k]) foothold_[k] = liftoff_[k];
      have_foothold_[k] = true;
    }
    was_stance_[k] = stance;
    reference_.stance[k] = stance;
    reference_.force.col(k) =
        stance ? Eigen::Vector3d(u.segment<3>(3 * k)) : Eigen::Vector3d::Zero();
    if (!stance) {
      const SwingFootReference swing = gait.swingFootReference(k, t, liftoff_[k], foothold_[k]);
      reference_.foot_position.col(k) = swing.position;
      reference_.foot_velocity.col(k) = swing.velocity;
      reference_.foot_acceleration.col(k) = swing.acceleration;
    }
  }
}

void PolicyReference::walkingFeet(double t, ConstVectorRef u) {
  // The walk plan's contact schedule, and its swing paths from lift-off to the footholds.
  const WalkModel& walk = legged_->walk->model();
  const WalkPlan& plan = legged_->walk->wbcPlan();
  for (int k = 0; k < num_feet_; ++k) {
    const bool stance = inContact(walk, plan, k, t);
    reference_.stance[k] = stance;
    reference_.force.col(k) =
        stance ? Eigen::Vector3d(u.segment<3>(3 * k)) : Eigen::Vector3d::Zero();
    if (!stance) {
      const SwingFootReference swing = swingPath(walk, plan, k, t);
      reference_.foot_position.col(k) = swing.position;
      reference_.foot_velocity.col(k) = swing.velocity;
      reference_.foot_acceleration.col(k) = swing.acceleration;
    }
  }
}

void PolicyReference::endEffectorReference() {
  // The end-effector where the reference posture puts it.
  forwardKinematics(model_, data_, reference_.q);
  updateFramePlacements(model_, data_);
  reference_.ee_position = data_.frame_placement[ocp_.ee_frame].translation;
  reference_.ee_velocity.noalias() =
      frameJacobian(model_, data_, ocp_.ee_frame).topRows<3>() * reference_.v;
}

bool PolicyReference::holdPosture(ConstVectorRef q) {
  if (have_posture_) return false;
  enterPosture(q);
  spdlog::warn("robot_server: no usable MPC policy: holding the posture");
  return true;
}

void PolicyReference::followPosture(ConstVectorRef q, ConstVectorRef v) {
  if (!have_posture_) enterPosture(q);
  reference_.q = q;
  reference_.v = v;
}

void PolicyReference::enterPosture(ConstVectorRef q) {
  have_posture_ = true;
  reference_.q = q;
  reference_.v.setZero();
  reference_.ee_task = false;
  if (legged_ != nullptr) {
    reference_.stance.assign(static_cast<std::size_t>(num_feet_), true);  // every foot down
    was_stance_.fill(true);
    have_foothold_.fill(false);  // the feet may have moved: new footholds when walking resumes
    const Vector forces = gravityCompensatingForces(legged_->info, q);
    for (int k = 0; k < num_feet_; ++k) {
      reference_.force.col(k) = forces.segment<3>(3 * k);
    }
  }
}

}  // namespace tether
