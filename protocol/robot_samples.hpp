#pragma once
// The robot's state and the joint command as the robot server and the robot interfaces use them,
// independent of the wire (protocol/state_codec.hpp turns them into tether_RobotState and
// tether_JointCommand and back). Joint vectors have a fixed capacity of tether_MAX_JOINTS: sizing
// and copying them allocates nothing. Joints in RobotModel::joint_names order
// (protocol/robot_interface.hpp); vectors in F_w.

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/clock.hpp"
#include "protocol/idl/tether.h"

namespace tether {

inline constexpr int kMaxJoints = static_cast<int>(tether_MAX_JOINTS);
inline constexpr int kMaxContacts = static_cast<int>(tether_MAX_CONTACTS);

/// A joint vector of at most kMaxJoints entries, stored in place.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;

/// The robot as its interface measured it.
struct RobotStateSample {
  std::uint64_t seq = 0;
  TimeNs stamp_ns = 0;     // the robot interface's clock
  JointVector q, dq, tau;  // [rad] or [m], their rates, measured torques [N m]
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();  // as measured, |q| ~ 1
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();        // [m/s]
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();       // [rad/s]
  std::array<bool, kMaxContacts> contact{};                              // feet in contact
  Eigen::Vector3d ft_force = Eigen::Vector3d::Zero();                    // F/T sensor wrench
  Eigen::Vector3d ft_torque = Eigen::Vector3d::Zero();

  int numJoints() const { return static_cast<int>(q.size()); }
  /// Sizes q, dq and tau to n (<= kMaxJoints) joints, zero. Allocates nothing.
  void setJoints(int n) {
    q.setZero(n);
    dq.setZero(n);
    tau.setZero(n);
  }
};

/// tau = tau_ff + kp (q_ref - q) + kd (dq_ref - dq) per joint.
struct JointCommandSample {
  std::uint64_t seq = 0;  // set by the robot interface when it sends
  TimeNs stamp_ns = 0;
  JointVector tau_ff, q_ref, dq_ref, kp, kd;

  int numJoints() const { return static_cast<int>(tau_ff.size()); }
  /// Sizes every vector to n (<= kMaxJoints) joints, zero. Allocates nothing.
  void setJoints(int n) {
    tau_ff.setZero(n);
    q_ref.setZero(n);
    dq_ref.setZero(n);
    kp.setZero(n);
    kd.setZero(n);
  }
};

}  // namespace tether
