#pragma once
// The base follows the target: each WBC tick, when x_d leaves the arm's comfortable reach, a goal
// pose for the base that brings it back (facing a target off its heading, turning in place for one
// behind), a velocity- and acceleration-limited base reference towards it, the trot started when
// the base must move and stopped on a cycle boundary once it has arrived; published as the walk
// plan.

#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "robot_server/teleop/walk_plan.hpp"

namespace tether {

/// The measured robot as the follower reads it (F_w).
struct BaseMeasurement {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();      // x, y, yaw (unwrapped)
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // horizontal
};

class BaseFollower {
 public:
  /// dt: the WBC's tick period (s).
  BaseFollower(std::shared_ptr<WalkPlanBoard> board, double dt);

  /// One tick at t: the goal from the target (x_d, v_d in F_w: where it will be a preview time
  /// on), the reference one tick on, the gait's window, the feet's lift-off positions (feet:
  /// measured, 3 x num_feet); publishes the plan.
  const WalkPlan& update(double t, const BaseMeasurement& base, const Eigen::Matrix3Xd& feet,
                         const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d);
  /// Starts again from the measured base at the next update, standing (after a lost plan).
  void reset();

  /// Trotting (from the start's scheduling to the stop).
  bool walking() const { return walking_; }
  const WalkPlan& plan() const { return plan_; }
  std::uint64_t walksStarted() const { return walks_started_; }

 private:
  void aimGoal(const Eigen::Vector3d& x_d);
  void scheduleGait(double t, const BaseMeasurement& base);
  void moveReference(double t, const BaseMeasurement& base);
  void trackFeet(double t, const Eigen::Matrix3Xd& feet);

  std::shared_ptr<WalkPlanBoard> board_;
  const WalkModel& model_;
  const WalkSettings& settings_;
  double dt_;
  WalkPlan plan_;
  bool started_ = false;
  bool walking_ = false;
  double at_rest_since_ = 0.0;
  std::uint64_t walks_started_ = 0;
};

}  // namespace tether
