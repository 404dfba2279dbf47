#pragma once
// The paper's position-to-position coupling with clutching, and the frames it lives in:
//   x_d = x_d0 + S R_rh (x_h - x_h0),  v_d = S R_rh v_h      in the robot's yaw frame F_r,
// then to the world F_w with the robot's current yaw frame. R_rh turns device axes (F_h) into
// robot-frame axes. On every clutch-in x_h0 and x_d0 are re-anchored, so the target never jumps.
// The handle's orientation is coupled the same way (OrientationCoupling).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/se3.hpp"

namespace tether {

/// Where x_d0 comes from on clutch-in.
enum class ReanchorSource {
  kLastTarget,   // the last commanded x_d: no jump in the target at all (default)
  kEndEffector,  // the robot's measured end-effector position (the paper's wording)
};

struct CouplingParameters {
  double scale = 1.0;  // S, robot metres per device metre
  Eigen::Matrix3d device_to_robot = Eigen::Matrix3d::Identity();  // R_rh
  Eigen::Vector3d target_min_robot =
      Eigen::Vector3d(-0.2, -1.0, 0.0);  // workspace limits on x_d in F_r
  Eigen::Vector3d target_max_robot = Eigen::Vector3d(1.5, 1.0, 1.5);
  ReanchorSource reanchor = ReanchorSource::kLastTarget;
  /// The handle's orientation drives R_d when the device measures one (false: position only).
  bool orientation = true;
  double rotation_scale = 1.0;  // s_R, robot radians per device radian of the turn since clutch-in
  /// a_d = S R_rh a_h is sent (the device's own acceleration, or AccelerationEstimate's at
  /// acceleration_cutoff_hz when it measures none).
  bool send_acceleration = true;
  double acceleration_cutoff_hz = 10.0;
};

struct TargetRobotFrame {
  Eigen::Vector3d x_d = Eigen::Vector3d::Zero();  // F_r
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();  // F_r
  bool limited = false;                           // x_d was clamped to the workspace limits
};

class PositionCoupling {
 public:
  explicit PositionCoupling(CouplingParameters parameters);

  /// Starts (or restarts) with the target at x_d_robot (F_r), not engaged.
  void reset(const Eigen::Vector3d& x_d_robot);
  /// Re-anchors: x_h0 = x_h and x_d0 = the last target or ee_robot (F_r), per parameters.
  void engage(const Eigen::Vector3d& x_h, const Eigen::Vector3d& ee_robot);
  /// The target for this tick: follows the device while engaged, holds (v_d = 0) otherwise.
  const TargetRobotFrame& update(const Eigen::Vector3d& x_h, const Eigen::Vector3d& v_h,
                                 bool engaged);

  const TargetRobotFrame& target() const { return target_; }
  const CouplingParameters& parameters() const { return parameters_; }

 private:
  CouplingParameters parameters_;
  Eigen::Vector3d x_h0_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_d0_ = Eigen::Vector3d::Zero();
  TargetRobotFrame target_;
};

struct OrientationTargetRobotFrame {
  Eigen::Matrix3d R_d = Eigen::Matrix3d::Identity();  // F_r
  Eigen::Vector3d omega_d = Eigen::Vector3d::Zero();  // F_r [rad/s]
};

/// The orientation coupling, in F_r like the position's: the handle's turn since clutch-in
/// dR_h = R_h R_h0^T (F_h) seen in robot axes, phi = Log(R_rh dR_h R_rh^T), scaled:
///   R_d = Exp(s_R phi) R_d0,  omega_d = s_R J_l(s_R phi) J_l(phi)^-1 R_rh omega_h,
/// so dR_d/dt = [omega_d]x R_d exactly (s_R = 1: R_d = R_rh dR_h R_rh^T R_d0, omega_d =
/// R_rh omega_h). Clutch-in re-anchors R_h0 and R_d0 (the last R_d, or the end effector's).
class OrientationCoupling {
 public:
  explicit OrientationCoupling(CouplingParameters parameters);

  /// Starts (or restarts) with the target at R_d_robot (F_r), not engaged.
  void reset(const Eigen::Matrix3d& R_d_robot);
  /// Re-anchors: R_h0 = R_h and R_d0 = the last target or ee_robot (F_r), per parameters.
  void engage(const Eigen::Quaterniond& R_h, const Eigen::Matrix3d& ee_robot);
  /// The target for this tick: follows the handle while engaged (and anchored to a handle
  /// orientation), holds (omega_d = 0) otherwise.
  const OrientationTargetRobotFrame& update(const Eigen::Quaterniond& R_h,
                                            const Eigen::Vector3d& omega_h, bool engaged);
  /// Engaged once on a handle orientation: R_d follows the handle.
  bool anchored() const { return anchored_; }
  const OrientationTargetRobotFrame& target() const { return target_; }

 private:
  CouplingParameters parameters_;
  Eigen::Matrix3d R_h0_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_d0_ = Eigen::Matrix3d::Identity();
  bool anchored_ = false;
  OrientationTargetRobotFrame target_;
};

// ---- frame transforms between F_h, F_r and F_w ----

/// A point in F_r to F_w with the robot's yaw frame T_wr.
inline Eigen::Vector3d robotToWorldPoint(const Transform& T_wr, const Eigen::Vector3d& p_r) {
  return T_wr.transformPoint(p_r);
}
inline Eigen::Vector3d worldToRobotPoint(const Transform& T_wr, const Eigen::Vector3d& p_w) {
  return T_wr.inverse().transformPoint(p_w);
}
/// A free vector (velocity, force) from F_w to F_h: f_h = R_rh^T R_wr^T f_w.
inline Eigen::Vector3d worldToDeviceVector(const Transform& T_wr, const Eigen::Matrix3d& R_rh,
                                           const Eigen::Vector3d& f_w) {
  return R_rh.transpose() * (T_wr.rotation.transpose() * f_w);
}
inline Eigen::Vector3d deviceToWorldVector(const Transform& T_wr, const Eigen::Matrix3d& R_rh,
                                           const Eigen::Vector3d& v_h) {
  return T_wr.rotation * (R_rh * v_h);
}

}  // namespace tether
