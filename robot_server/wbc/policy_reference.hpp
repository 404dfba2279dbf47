#pragma once
// The policy reference: the MPC's policy at t and the WBC input u -> what the WBC is asked to do
// (posture, velocities, contact forces, swing feet along the gait from their footholds); or,
// without a usable policy, the posture the robot had.

#include <array>
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "common/model/robot_data.hpp"
#include "robot_server/ocp/feedback_policy.hpp"
#include "robot_server/teleop/centroidal_model.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_ocp.hpp"
#include "robot_server/wbc/whole_body_controller.hpp"

namespace tether {

class PolicyReference {
 public:
  /// legged: the legged manipulator's formulation (its feet and gait), nullptr for a fixed base;
  /// initial: the reference before any policy; dt: the WBC's tick period (s).
  PolicyReference(const TeleopOcp& ocp, const LeggedOcp* legged, WbcReference initial, double dt);

  /// A new policy arrived: the joint feedback integrated since the last one restarts.
  void onNewPolicy() { joint_offset_.setZero(); }
  /// The reference from the policy at t (located at `at`) with the WBC input u; feet: the
  /// measured foot positions (F_w). False when the policy's nominal state or u is not finite (the
  /// reference is unchanged).
  bool fromPolicy(const FeedbackPolicy& policy, const PolicyPoint& at, double t, ConstVectorRef u,
                  const Eigen::Matrix3Xd& feet);
  /// Without a usable policy: the posture q the robot has now, held from the first call on (every
  /// foot down). Returns true on that first call.
  bool holdPosture(ConstVectorRef q);
  /// The safe stop's posture trajectory (q, v): every foot down, contact forces carrying the
  /// weight (those of the first call's q), no end-effector task.
  void followPosture(ConstVectorRef q, ConstVectorRef v);
  /// Forgets the held posture (after damping, or a safe stop ending): the next holdPosture() takes
  /// the robot's again.
  void releasePosture() { have_posture_ = false; }

  const WbcReference& reference() const { return reference_; }

 private:
  void legReference(double t, ConstVectorRef u, const Eigen::Matrix3Xd& feet);
  /// The feet while walking (LeggedOcp::walk): the walk plan's schedule and swing paths.
  void walkingFeet(double t, ConstVectorRef u);
  void endEffectorReference();
  void enterPosture(ConstVectorRef q);

  const TeleopOcp& ocp_;
  const LeggedOcp* legged_;
  const RobotModel& model_;
  int nj_;
  double dt_;
  RobotData data_;  // kinematics at the reference
  std::unique_ptr<CentroidalModelCache> centroidal_;
  WbcReference reference_;
  Vector x_bar_, u_bar_;
  Vector joint_offset_;  // integral of (v_j - v_bar_j) since the policy arrived
  bool have_posture_ = false;
  // Gait: where each swing foot lifted off, and its foothold (where it first lifted off: every
  // swing of a trot in place touches down there again, so slips and tracking errors do not add up
  // from step to step).
  int num_feet_ = 0;
  std::array<Eigen::Vector3d, CentroidalModelInfo::kMaxFeet> liftoff_{};
  std::array<Eigen::Vector3d, CentroidalModelInfo::kMaxFeet> foothold_{};
  std::array<bool, CentroidalModelInfo::kMaxFeet> have_foothold_{};
  std::array<bool, CentroidalModelInfo::kMaxFeet> was_stance_{};
};

}  // namespace tether
