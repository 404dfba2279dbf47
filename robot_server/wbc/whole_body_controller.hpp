#pragma once
// The whole-body controller's QP, every tick (400 Hz default, up to 1 kHz), in the model's
// coordinates (floating base as position + ZYX Euler angles, v = dq/dt):
//
//   decision z = (qdd in R^nv, f_c of the stance feet in R^{3 n_s})
//   min  w_b |qdd_b - a_b*|^2 + w_j |qdd_j - a_j*|^2 + w_ee |J_ee qdd + Jd_ee v - a_ee*|^2
//        + w_sw sum_swing |J_k qdd + Jd_k v - a_k*|^2 + w_f |f_c - f_ref|^2 + eps |z|^2
//   s.t. M_b qdd + h_b = J_c,b^T f_c + J_s,b^T W_ext  (floating-base rows of the equations of
//   motion)
//        J_k qdd + Jd_k v = -k_st v_k, k in stance  (stance feet stop: no acceleration, a foot that
//                                                    touched down moving is braked)
//        f_z >= f_min, |f_x|, |f_y| <= mu_p f_z      (friction pyramid inside the cone)
//        -tau_max <= M_j qdd + h_j - J_c,j^T f_c - J_s,j^T W_ext <= tau_max
//
// with a* = kp (q_ref - q) + kd (v_ref - v) from the references the policy gives (weighted WBC as
// legged_control's); a swing foot's a* = a_ref + kp (p_ref - p) + kd (v_ref - v), the feedforward
// acceleration of its height profile included. The joint torques
// tau = M_j qdd + h_j - J_c,j^T f_c - J_s,j^T W_ext go to the robot with the drive's PD around
// (q_ref, v_ref). For a fixed base there are no base rows and no feet.
//
// W_ext = (F; tau) is the measured external wrench at the F/T sensor frame s (F_w, torque about
// the sensor origin, the tool's weight removed: what the surroundings push on the robot), a known
// generalized force J_s^T W_ext in the equations of motion (J_s world-aligned at the sensor
// origin), clamped in magnitude and low-pass filtered (setExternalWrench, once per tick). Without
// it a steady push on the end-effector is a disturbance only the feedback of the tasks sees.
// Jd v (the Jacobians' time derivative along v) comes from a central difference of J(q + s v) v
// in s, exact to ~1e-9 at these velocities. Allocates nothing per tick after construction.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "common/model/robot_setup.hpp"
#include "robot_server/wbc/qp_solver.hpp"
#include "robot_server/wbc/wbc_settings.hpp"

namespace tether {

/// The feet that may touch the ground: their model frames (empty for a fixed base) and the
/// friction coefficient mu of their contacts, the MPC's (LeggedTaskSettings::friction_coefficient);
/// the QP's pyramid uses mu / sqrt(2).
struct WbcFeet {
  std::vector<int> frames;
  double friction_coefficient = 0.0;  // > 0 when there are feet
};

/// What the WBC is asked to do this tick (model coordinates).
struct WbcReference {
  Eigen::VectorXd q;  // nq: base pose and joint positions
  Eigen::VectorXd v;  // nv
  Eigen::Vector3d ee_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d ee_velocity = Eigen::Vector3d::Zero();
  bool ee_task = true;
  /// Per foot (the order given at construction): in stance, the desired contact force (F_w);
  /// in swing, the desired foot position and velocity.
  std::vector<bool> stance;
  Eigen::Matrix3Xd force;
  Eigen::Matrix3Xd foot_position;
  Eigen::Matrix3Xd foot_velocity;
  Eigen::Matrix3Xd foot_acceleration;  // feedforward of the swing trajectory
};

struct WbcOutput {
  QpStatus status = QpStatus::kInvalidInput;
  bool constrained = true;  // false: the inequalities were dropped to find any solution
  Eigen::VectorXd tau;      // actuated joints, model order, saturated at the limits
  Eigen::VectorXd qdd;      // nv
  Eigen::Matrix3Xd force;   // per foot (zero in swing)
  int qp_iterations = 0;
  double qp_time_s = 0.0;  // wall clock of the QP alone
};

/// The WBC's per-tick data (Model/Data split): everything compute() writes, sized once at
/// construction from the model (nv, nj actuated joints, nb base dofs, nq) and the number of feet
/// nf, so that no tick allocates. The QP matrices are sized for all feet in stance; a tick uses
/// their top-left blocks (nz = nv + 3 n_stance variables, me = nb + 3 n_stance equalities, mi = 5
/// n_stance + 2 nj inequalities).
struct WbcData {
  WbcData(const RobotModel& model, int num_feet);

  // Kinematics and dynamics at the measured (q, v) (kinematics()).
  RobotData robot;                              // the model's data at q
  RobotData fd_robot;                           // at q +- s v, for Jd v
  Eigen::MatrixXd M;                            // nv x nv: mass matrix
  Eigen::VectorXd h;                            // nv: nonlinear effects minus J_s^T W_ext
  std::vector<Eigen::Matrix3Xd> foot_jacobian;  // nf of 3 x nv: linear rows, world-aligned
  std::vector<Eigen::Vector3d> foot_bias;       // nf: Jd v
  std::vector<Eigen::Vector3d> foot_position;   // nf: F_w
  std::vector<Eigen::Vector3d> foot_velocity;   // nf: J v
  Eigen::Matrix3Xd ee_jacobian;                 // 3 x nv: linear rows
  Eigen::Vector3d ee_bias, ee_position, ee_velocity;
  Eigen::Matrix<double, 6, Eigen::Dynamic> wrench_jacobian;  // 6 x nv: at the wrench frame
  Eigen::VectorXd q_fd;                                      // nq: q +- s v
  Eigen::Matrix3Xd Jt;                                       // 3 x nv: a Jacobian at q +- s v

  // The QP (initializeQp and the formulate*Task functions), its solution (solveQp).
  Eigen::MatrixXd H;  // (nv + 3 nf) square: cost Hessian
  Eigen::VectorXd g;  // nv + 3 nf: cost gradient
  Eigen::MatrixXd A;  // (nb + 3 nf) x (nv + 3 nf): equalities A z = b
  Eigen::VectorXd b;  // nb + 3 nf
  Eigen::MatrixXd C;  // (5 nf + 2 nj) x (nv + 3 nf): inequalities C z >= d
  Eigen::VectorXd d;  // 5 nf + 2 nj
  Eigen::VectorXd z;  // nv + 3 nf: (qdd, f_c of the stance feet)
};

class WholeBodyController {
 public:
  /// feet: in the order of WbcReference's per-foot columns; ee_frame: the end-effector;
  /// wrench_frame: where the external wrench acts (the F/T sensor; -1: the end-effector).
  WholeBodyController(const RobotModel& model, WbcFeet feet, int ee_frame, WbcSettings settings,
                      int wrench_frame = -1);
  /// The robot of a setup (which outlives the controller): its feet and their friction, its end
  /// effector, the external wrench at its F/T sensor (the end effector without one).
  WholeBodyController(const RobotSetup& robot, WbcSettings settings);

  const WbcSettings& settings() const { return settings_; }
  double frictionCoefficient() const { return friction_coefficient_; }
  int numFeet() const { return static_cast<int>(feet_.size()); }
  /// A reference sized for this model with q = q0, v = 0, all feet in stance, zero forces.
  WbcReference makeReference(const Eigen::VectorXd& q0) const;

  /// One tick at the measured (q, v). Allocates nothing.
  const WbcOutput& compute(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                           const WbcReference& reference);
  const WbcOutput& output() const { return output_; }

  /// The measured external wrench on the robot at the wrench frame (F_w; torque about the frame's
  /// origin) for the following compute()s: clamped to the limits, then low-pass filtered at
  /// external_wrench_cutoff_hz with the tick period 1 / rate_hz. A non-finite sample is ignored.
  /// No effect while settings().external_wrench is off.
  void setExternalWrench(const Eigen::Vector3d& force_world, const Eigen::Vector3d& torque_world);
  /// Forgets the filter's state (the next sample is taken as it is).
  void resetExternalWrench();
  /// The filtered wrench (force; torque) that compute() applies (zero while off).
  const Eigen::Matrix<double, 6, 1>& externalWrench() const { return external_wrench_; }

  /// The drive's PD gains per actuated joint (capped so an explicit PD at drive_rate_hz stays
  /// stable on joints of small inertia, as the bring-up controller does) and the damping mode's.
  const Eigen::VectorXd& driveKp() const { return drive_kp_; }
  const Eigen::VectorXd& driveKd() const { return drive_kd_; }
  const Eigen::VectorXd& dampingKd() const { return damping_kd_; }
  const Eigen::VectorXd& torqueLimit() const { return tau_max_; }

  /// End-effector position and velocity at the last compute()'s (q, v).
  const Eigen::Vector3d& eePosition() const { return data_.ee_position; }
  const Eigen::Vector3d& eeVelocity() const { return data_.ee_velocity; }

 private:
  /// This tick's QP: nz variables (qdd, f_c of the stance feet), me equalities, mi inequalities.
  struct QpShape {
    int nz, me, mi;
  };

  /// drive_kp_, drive_kd_, damping_kd_ and tau_max_ from the effort limits at the nominal pose.
  void computeDriveGains();
  void kinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& v);
  QpShape qpShape(const WbcReference& r) const;
  /// H = eps I, g = 0, A = 0, C = 0 (the tasks below add to them).
  void initializeQp(const QpShape& shape);
  // Costs.
  void formulatePostureTask(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                            const WbcReference& r, const QpShape& shape);
  void formulateEndEffectorTask(const WbcReference& r, const QpShape& shape);
  void formulateSwingLegTask(const WbcReference& r, const QpShape& shape);
  void formulateContactForceTask(const WbcReference& r, const QpShape& shape);
  // Equalities.
  void formulateFloatingBaseEomTask(const WbcReference& r, const QpShape& shape);
  void formulateStanceFootTask(const WbcReference& r, const QpShape& shape);
  // Inequalities.
  void formulateTorqueLimitTask(const WbcReference& r, const QpShape& shape);
  void formulateFrictionConeTask(const WbcReference& r, const QpShape& shape);
  /// Solves into data_.z (without the inequalities if they fail); true when solved.
  bool solveQp(const QpShape& shape);
  /// qdd, f_c and the saturated joint torques from data_.z.
  void recoverTorques(const WbcReference& r, const QpShape& shape);

  const RobotModel& model_;
  WbcSettings settings_;
  std::vector<int> feet_;
  double friction_coefficient_;
  int ee_frame_;
  int wrench_frame_;
  int nv_, nj_, nb_;
  DenseQpSolver qp_;
  WbcOutput output_;
  WbcData data_;
  // The external wrench's filter (setExternalWrench).
  Eigen::Matrix<double, 6, 1> external_wrench_ = Eigen::Matrix<double, 6, 1>::Zero();
  bool have_external_wrench_ = false;
  Eigen::VectorXd drive_kp_, drive_kd_, damping_kd_, tau_max_;
};

}  // namespace tether
