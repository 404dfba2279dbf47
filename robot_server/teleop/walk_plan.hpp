#pragma once
// Walking while teleoperating: the walk plan (the base's reference motion, the trot's window and
// where each foot's next swing lifts off), and what the MPC and the WBC both read from it: the
// base reference at t, the footholds (Raibert's heuristic with capture-point feedback) and the
// swing feet's paths.

#include <array>
#include <limits>
#include <memory>
#include <utility>

#include <Eigen/Core>

#include "common/config.hpp"
#include "common/model/robot_setup.hpp"
#include "common/settings_table.hpp"
#include "common/triple_buffer.hpp"
#include "robot_server/teleop/gait.hpp"

namespace tether {

/// deploy/robot.yaml's `walk` map. Off by default: the robot stands (or trots in place with
/// legged_manipulator.gait: trot), and the workspace is the arm's reach.
struct WalkSettings {
  bool enabled = false;
  double speed = 0.4;             // m/s: the base reference's speed limit
  double acceleration = 1.0;      // m/s^2
  double yaw_rate = 0.6;          // rad/s
  double yaw_acceleration = 1.0;  // rad/s^2
  double reach_radius = 0.15;     // m: the target's comfortable horizontal distance from the arm's
                                  // nominal end-effector position (F_r)
  double face_bearing = 0.1;      // rad: a target farther off the base's heading turns the base
  double turn_in_place = 0.6;     // rad: with more yaw to go, the base turns before it walks
  double start_distance = 0.05;   // m: the gait starts when the base must move farther
  double arrive_distance = 0.02;  // m: the base has arrived within it (and 0.05 rad)
  double lead_time = 0.15;        // s: a start or stop is scheduled this far ahead
  double preview_time = 0.5;      // s: the base aims where the target will be, x_d + T v_d
  double max_lag = 0.15;          // m: the reference waits while the base lags farther behind
  double capture_gain = 0.5;      // k of the footholds' capture-point feedback
  double max_step = 0.15;         // m: a foothold's reach from the foot's nominal position
  double base_position_weight = 200.0;  // MPC: the base's (x, y) on its reference
  double base_yaw_weight = 100.0;       // MPC: its yaw
  double base_velocity_weight = 20.0;   // MPC: the CoM's horizontal velocity, h_xy / m
  double swing_position_gain = 5.0;     // 1/s: MPC swing feet's horizontal path feedback
  bool tool_inertia = true;  // the F/T wrench without the tool's inertial force (the gait's)

  static const SettingsTable<WalkSettings>& table();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Reads `walk` (absent: off); every key checked.
WalkSettings readWalkSettings(const ConfigNode& walk);

/// The base's horizontal pose (x, y, yaw) in F_w and its rate.
struct BasePose2 {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();
};

/// One walk plan: made by the base follower at t, read by the MPC's terms and the WBC's swing
/// paths.
struct WalkPlan {
  static constexpr int kMaxFeet = LeggedSetup::kMaxFeet;
  double t = 0.0;                                            // s, when it was made
  GaitWindow trot{std::numeric_limits<double>::infinity()};  // standing: never starts
  BasePose2 base;                                            // the base reference at t
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();            // where the reference comes to rest
  Eigen::Vector3d base_measured = Eigen::Vector3d::Zero();   // the base's (x, y, yaw) at t
  Eigen::Vector2d base_velocity = Eigen::Vector2d::Zero();   // measured (F_w), for the feedback
  // Per foot: where its current swing lifted off, or its next one lifts off (in stance: where it
  // stands).
  std::array<Eigen::Vector3d, kMaxFeet> foot_start{};
};

/// What the plan's functions need of the robot, fixed at construction.
struct WalkModel {
  static constexpr int kMaxFeet = WalkPlan::kMaxFeet;
  WalkSettings settings;
  std::shared_ptr<const GaitSchedule> gait;  // a trot's structure (legged_manipulator's period...)
  int num_feet = 0;
  std::array<Eigen::Vector2d, kMaxFeet> foot_offset{};  // nominal feet in F_r (base origin)
  Eigen::Vector2d ee_offset = Eigen::Vector2d::Zero();  // nominal end effector in F_r
  double com_height = 0.5;                              // m, nominal CoM above the feet
  double gravity = 9.81;                                // m/s^2
};

/// The base reference at t: the plan's reference moving on at its rate, coming to rest at the goal.
BasePose2 baseReference(const WalkPlan& plan, double t);
/// Whether foot is in contact at t.
bool inContact(const WalkModel& model, const WalkPlan& plan, int foot, double t);
/// Where foot touches down at t_touchdown: below its nominal position on the base's planned motion
/// (the measured base moved on as the reference moves from t to t_touchdown: a reference ahead of
/// the base does not drag the feet beyond its reach), ahead by half a stance's travel, plus the
/// capture-point feedback k (v - v_ref) sqrt(h / g) on the measured velocity; within max_step of
/// the nominal position; at its lift-off height.
Eigen::Vector3d foothold(const WalkModel& model, const WalkPlan& plan, int foot,
                         double t_touchdown);
/// A swinging foot's path at t: from where that swing lifted off (the plan's foot_start for the
/// current or next swing, else the previous swing's foothold) to its foothold. In stance: where it
/// stands, at rest.
SwingFootReference swingPath(const WalkModel& model, const WalkPlan& plan, int foot, double t);

/// The plan as each thread sees it: the WBC thread publishes the newest, the MPC thread takes it at
/// the start of each solve (beginSolve) and its workers read that one throughout the solve.
class WalkPlanBoard {
 public:
  explicit WalkPlanBoard(WalkModel model) : model_(std::move(model)) {}
  const WalkModel& model() const { return model_; }
  /// WBC thread.
  void publish(const WalkPlan& plan) {
    wbc_plan_ = plan;
    buffer_.write(plan);
  }
  const WalkPlan& wbcPlan() const { return wbc_plan_; }
  /// MPC thread, before a solve (OptimalControlProblem::preSolve).
  void beginSolve() const {
    if (buffer_.update()) solve_plan_ = buffer_.read();
  }
  const WalkPlan& solvePlan() const { return solve_plan_; }

 private:
  WalkModel model_;
  WalkPlan wbc_plan_;
  mutable TripleBuffer<WalkPlan> buffer_;
  mutable WalkPlan solve_plan_;
};

}  // namespace tether
