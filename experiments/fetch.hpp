#pragma once
// The fetch experiment (walking while teleoperating, lockstep): the simulated operator indexes the
// target with the clutch, stroke by stroke, to a point 1.5 m ahead of the robot, holds it there,
// then brings it back; with walk.enabled the base follows on a trot. Per controller mode: the
// end-effector's error to the operator's target while walking and while standing, the base's
// path, falls, stance foot slip, the MPC's solves; and the same run with walking off.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "experiments/experiments.hpp"
#include "operator_station/human/intended_trajectory.hpp"

namespace tether {

/// The operator's hand, stroke by stroke across the device's workspace centre (F_h): the clutch
/// held while it moves by stroke_m along direction and rests (the grip lags the intent), released
/// while it goes back and rests; then still for end_hold_s. and_back: a hold at the far point,
/// then the same strokes back. The hand ends at -stroke_m / 2 along direction, clutch released.
std::vector<SampledTrajectory::Point> indexingStrokePoints(const Eigen::Vector3d& direction,
                                                           int strokes, double stroke_m,
                                                           bool and_back, double end_hold_s);

/// Walking on at both ends of a world, with the operator's wider target limits.
void enableWalking(WorldConfig& config);

/// The simulator's truth while walking: a stance foot's slip since its touch-down, the base's
/// lowest height and largest tilt. tick() after every server tick.
struct WalkGroundTruth {
  const SimWorld& world;
  std::vector<Eigen::Vector3d> touchdown;
  std::vector<bool> was_contact;
  double max_slip = 0.0, min_height = 1e9, max_tilt = 0.0;

  explicit WalkGroundTruth(const SimWorld& w);
  void tick();
  /// The base below 80 % of its standing height or tilted beyond 0.5 rad.
  bool fell(double standing_height_m) const;
};

/// How the operator takes the target out: clutch strokes (a stroke carries it 0.3 m in 0.8 s,
/// faster than the base walks) or the device's rate band (walk.rate_band: the base driven at up
/// to 0.3 m/s, the target carried with it: a speed the base follows).
enum class FetchDrive { kClutchStrokes, kRateBand };
const char* toString(FetchDrive drive);

struct FetchResult {
  ControllerMode mode = ControllerMode::kAugmented;
  bool walk = true;
  FetchDrive drive = FetchDrive::kClutchStrokes;
  double walking_median_m = 0.0, walking_p90_m = 0.0;    // |ee - x_d| while the gait runs
  double standing_median_m = 0.0, standing_p90_m = 0.0;  // and while every foot is down
  double walking_s = 0.0;                                // time the gait ran
  double far_error_m = 0.0;     // |ee - the far point| at the end of the hold there (the rate band:
                                // |ee - x_d| as the hand leaves the band ahead)
  double back_error_m = 0.0;    // |ee - the start| at the end
  double back_target_m = 0.0;   // |x_d - the start| at the end (the rate band's return)
  double target_reach_m = 0.0;  // the farthest x_d went from the start (horizontally)
  double base_travel_m = 0.0;   // farthest the base went from its start
  double base_speed_m_s = 0.0;  // its fastest (0.25 s average)
  double back_at_s = 0.0;  // after the operator's first stroke: back within 3 cm, standing for good
  bool fell = false;       // the base below 80 % of its height or tilted beyond 0.5 rad
  double min_height_m = 0.0, max_tilt_rad = 0.0;
  double max_slip_m = 0.0;  // a stance foot's horizontal travel since its touch-down
  std::uint64_t walks = 0;  // gait starts
  std::uint64_t mpc_calls = 0, mpc_failures = 0;
  double mpc_rate_hz = 0.0;  // calls per second of simulated time
  std::vector<double> t;
  std::vector<Eigen::Vector3d> base, x_cmd, ee;  // F_w, one sample per 10 ms
};

/// One run: mode, with or without walking, by clutch strokes or the rate band.
FetchResult runFetch(const ExperimentOptions& options, ControllerMode mode, bool walk,
                     FetchDrive drive = FetchDrive::kClutchStrokes);

/// One seeded trial: the operator strokes the target to a random point up to 2 m away in any
/// direction (augmented, walking).
struct WalkTrialResult {
  double bearing_rad = 0.0, distance_m = 0.0;  // of the target from the end effector's start
  double base_travel_m = 0.0;
  double end_error_m = 0.0;  // |ee - x_d| at the end, standing again
  double walking_median_m = 0.0, walking_p90_m = 0.0;
  double max_slip_m = 0.0;
  bool fell = false;
  bool standing_at_end = false;
};
std::vector<WalkTrialResult> runWalkTrials(const ExperimentOptions& options, int trials);

/// The table of the runs and fetch.json (returns its path).
std::string fetchTable(const std::vector<FetchResult>& runs);
std::string writeFetch(const std::vector<FetchResult>& runs,
                       const std::vector<WalkTrialResult>& trials, const std::string& dir);

}  // namespace tether
