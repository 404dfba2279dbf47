#pragma once
// The paper's two proposed extensions, each mode side by side in lockstep, the operator station's
// simulated device sending what it measures:
//   orientation: seeded 6-DoF reaches (position and a turn of the wrist at once, minimum jerk,
//     holds between), with mpc.augment_orientation; the end effector's angle to the operator's
//     R_d and its distance to x_d over the moving segments;
//   acceleration: strokes with abrupt reversals, with and without a_d (mpc.augment_acceleration,
//     the operator sending it); the tracking error and each reversal's overshoot: how far the end
//     effector goes beyond the target's turning point along the stroke.

#include <string>
#include <vector>

#include "experiments/experiments.hpp"

namespace tether {

/// The robot the 6-DoF reaches start from: the shipped quadruped, its wrist bent away from the
/// singularity of its nominal posture (the profile says why).
inline constexpr const char* kWristBentProfile =
    "experiments/robots/quadruped_manipulator_wrist_bent.profile.yaml";

struct OrientationMotion {
  double radius_m = 0.03;      // device (x 3 coupling at the robot)
  double max_angle_rad = 0.6;  // each pose's turn of the handle from the start, in [max/2, max]
  double move_s = 0.8;         // minimum jerk
  double hold_s = 0.4;
  double duration_s = 6.0;  // scored, after the warm-up
  /// false: the simulated device has no wrist (position only, today's fixed orientation): the
  /// position figures to compare with (the angles are then NaN).
  bool wrist = true;
  /// The quadruped's profile, its nominal posture where the reaches start (empty: the shipped
  /// one, deploy/robots).
  std::string profile = kWristBentProfile;
  /// The server's mpc.augment_orientation (false: the paper's state, the orientation ignored).
  bool augment_orientation = true;
};

struct OrientationResult {
  ControllerMode mode = ControllerMode::kAugmented;
  // Over the moving segments: the angle of R_ee R_d^T (rad) and |x_ee - x_d| (m).
  double median_angle_rad = 0.0, p90_angle_rad = 0.0, max_angle_rad = 0.0;
  double median_position_m = 0.0, p90_position_m = 0.0;
  std::vector<double> t, angle, position;  // every scored sample
  std::vector<bool> moving;
  bool wrist = true;
  bool left_running = false;
};
OrientationResult runOrientation(const ExperimentOptions& options, ControllerMode mode,
                                 const OrientationMotion& motion = {});

struct ReversalMotion {
  double amplitude_m = 0.03;  // device, along F_h y
  double speed_m_s = 0.15;
  double reversal_s = 0.1;  // the velocity turns from +speed to -speed over this
  double duration_s = 5.0;  // scored, after the warm-up
};

struct ReversalResult {
  ControllerMode mode = ControllerMode::kAugmented;
  bool acceleration = false;  // a_d augmented (and sent)
  double median_error_m = 0.0, p90_error_m = 0.0;
  // Per reversal: the end effector's furthest point beyond the target's turning point along the
  // stroke (0 when it turns short of it).
  std::vector<double> overshoots;
  double mean_overshoot_m = 0.0, max_overshoot_m = 0.0;
  std::vector<double> t, error, stroke_cmd, stroke_ee;  // along the stroke (F_w, m)
  bool left_running = false;
};
ReversalResult runReversals(const ExperimentOptions& options, ControllerMode mode,
                            bool acceleration, const ReversalMotion& motion = {});

/// orientation.json / acceleration.json and their CSV traces in dir; returns the files written.
std::vector<std::string> writeOrientationResults(const std::vector<OrientationResult>& results,
                                                 const OrientationMotion& motion,
                                                 const std::string& dir);
std::vector<std::string> writeReversalResults(const std::vector<ReversalResult>& results,
                                              const ReversalMotion& motion, const std::string& dir);
/// The tables printed by tether_experiments.
std::string orientationTable(const std::vector<OrientationResult>& results);
std::string reversalTable(const std::vector<ReversalResult>& results);

}  // namespace tether
