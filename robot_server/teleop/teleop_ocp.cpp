#include "robot_server/teleop/teleop_ocp.hpp"

#include "common/rotations.hpp"

namespace tether {

Matrix TeleopOcp::coldStartInputs(int num_nodes) const {
  return u_nominal.replicate(1, num_nodes);
}

Eigen::Vector3d TeleopOcp::eePosition(ConstVectorRef x) const {
  KinematicsCache kinematics(model->model());
  kinematics.update(x.segment(q_offset, model->model().nq));
  return kinematics.placement(ee_frame).translation;
}

Eigen::Matrix3d TeleopOcp::eeRotation(ConstVectorRef x) const {
  KinematicsCache kinematics(model->model());
  kinematics.update(x.segment(q_offset, model->model().nq));
  return kinematics.placement(ee_frame).rotation;
}

Eigen::Vector3d TeleopOcp::orientationTarget(const Eigen::Matrix3d& rotation_d) const {
  return so3Log(rotation_d * ee_rotation_ref.transpose());
}

}  // namespace tether
