#pragma once
// The base follows the target: each WBC tick, when x_d leaves the arm's comfortable reach, a goal
// pose for the base that brings it back (facing a target off its heading, turning in place for one
// behind), a velocity- and acceleration-limited base reference towards it (the operator's base
// command, while there is one, starting the trot at once and giving the heading and the yaw rate),
// the trot started when the base must move and stopped on a cycle boundary once it has arrived or
// is halted; published as the walk plan.

#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "robot_server/teleop/walk_plan.hpp"

namespace tether {

/// The measured robot as the follower reads it (F_w).
struct BaseMeasurement {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();      // x, y, yaw (unwrapped)
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // horizontal
};

/// What the operator asks of the base this tick (the governor's AppliedTarget).
struct BaseDrive {
  /// (v_x, v_y) [m/s] in the robot's yaw frame F_r and the yaw rate [rad/s]; zero: none.
  Eigen::Vector3d command = Eigen::Vector3d::Zero();
  /// Stand as soon as the feet allow (the link lost, an e-stop, the shutdown): the reference
  /// brakes to rest, the trot stops on the next cycle boundary, no walk starts.
  bool halt = false;
  /// Where the base's origin must not go (F_w, horizontal; empty: anywhere): an obstacle grown by
  /// the base's footprint. The goal is cut where the line from the reference enters it, and the
  /// reference never enters it.
  Eigen::AlignedBox2d keep_out;
};

class BaseFollower {
 public:
  /// dt: the WBC's tick period (s).
  BaseFollower(std::shared_ptr<WalkPlanBoard> board, double dt);

  /// One tick at t: the goal from the target (x_d, v_d in F_w: where it will be a preview time
  /// on), the reference one tick on, the gait's window, the feet's lift-off positions (feet:
  /// measured, 3 x num_feet); publishes the plan. drive: the operator's base command, which while
  /// it is not zero starts the trot at once, keeps the heading the operator's and turns it at the
  /// commanded yaw rate (within walk.yaw_rate), the translation following the target the station
  /// carries with the command; or the halt.
  const WalkPlan& update(double t, const BaseMeasurement& base, const Eigen::Matrix3Xd& feet,
                         const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d,
                         const BaseDrive& drive = {});
  /// Starts again from the measured base at the next update, standing (after a lost plan).
  void reset();

  /// Trotting (from the start's scheduling to the stop).
  bool walking() const { return walking_; }
  const WalkPlan& plan() const { return plan_; }
  std::uint64_t walksStarted() const { return walks_started_; }
  /// The reference follows the operator's base command (not zero, no halt) this tick.
  bool commanded() const { return commanded_; }

 private:
  void aimGoal(const Eigen::Vector3d& x_d);
  void scheduleGait(double t, const BaseMeasurement& base);
  /// Driven or halted: the gait runs while the command does, and stops on the next cycle
  /// boundary once the halted reference is at rest. True when it decided this tick's gait.
  /// Driven too late to cancel a scheduled stop, the trot starts again a lead time after it.
  bool scheduleDrive(double t, const BaseMeasurement& base, const BaseDrive& drive);
  void moveReference(double t, const BaseMeasurement& base);
  /// Halted: the reference braked to rest at the walk's accelerations, the goal riding with it.
  void brakeReference();
  /// A new keep-out (or the reference restarted): a reference inside it is let out, and held out
  /// once it is.
  void judgeKeepOut(const Eigen::AlignedBox2d& keep_out, const Eigen::Vector2d& reference);
  /// The goal and the reference kept out of drive.keep_out: cut where the line to them enters it,
  /// on its face exactly; from a face they may leave it or run along it.
  void keepOut(const Eigen::AlignedBox2d& keep_out, const Eigen::Vector2d& previous_reference);
  /// A walk starts: the trot a lead time on.
  void startWalk(double t);
  /// The trot stopped: standing.
  void stand(const BaseMeasurement& base);
  /// The trot's stop on the first cycle boundary a lead time ahead (every foot down from then).
  void stopOnCycleBoundary(double t);
  void trackFeet(double t, const Eigen::Matrix3Xd& feet);

  std::shared_ptr<WalkPlanBoard> board_;
  const WalkModel& model_;
  const WalkSettings& settings_;
  double dt_;
  WalkPlan plan_;
  bool started_ = false;
  bool walking_ = false;
  bool commanded_ = false;
  bool driven_this_walk_ = false;  // the operator's command moved the base since the gait started
  double at_rest_since_ = 0.0;
  Eigen::AlignedBox2d keep_out_;    // the keep-out judged last (empty: none yet)
  bool escaping_keep_out_ = false;  // the reference started inside it and is not out yet
  std::uint64_t walks_started_ = 0;
};

}  // namespace tether
