#pragma once
// Walk and push (walking while teleoperating, lockstep): the block stands 2 m beyond the end
// effector's reach; the simulated operator indexes the target to a few centimetres before its
// face with clutch strokes (the base trots after it), waits for the robot to stand, then pushes
// the face as the contact trials do. Per mode and one-way delay: the contact trials' instability
// criterion, the force rendered against the one measured, the tracking while walking and
// standing, the base's path, falls, stance foot slip and the MPC's solves.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "experiments/experiments.hpp"

namespace tether {

struct WalkAndPushTrial {
  std::uint64_t seed = 0;
  ContactTrial contact;    // the push, scored as a contact trial (contact.unstable, .why, ...)
  bool arrived = false;    // the base stood before the block, the end effector on its target
  double arrived_s = 0.0;  // when (s since the operator took the handle)
  double walking_median_m = 0.0, walking_p90_m = 0.0;    // |ee - x_d| while the gait runs
  double standing_median_m = 0.0, standing_p90_m = 0.0;  // while standing, before the push
  double walked_m = 0.0;                                 // the base's travel from its start
  double base_speed_m_s = 0.0;                           // its fastest (0.3 s average)
  bool fell = false;
  double max_slip_m = 0.0;  // a stance foot's horizontal travel since its touch-down
  std::uint64_t mpc_calls = 0, mpc_failures = 0;
  double mpc_rate_hz = 0.0;                // calls per second of simulated time
  std::vector<Eigen::Vector3d> base_path;  // (t, x, y) of the base in F_w, 10 Hz
};

struct WalkAndPushResult {
  ControllerMode mode = ControllerMode::kAugmented;
  double one_way_delay_s = 0.0;
  std::vector<WalkAndPushTrial> trials;
  int unstable_trials = 0, falls = 0, arrivals = 0;
  double walking_median_m = 0.0, walking_p90_m = 0.0;  // the trials' mean of each one's figure
  double standing_median_m = 0.0, standing_p90_m = 0.0;
  double max_slip_m = 0.0;
  double mean_rendered_over_measured = 0.0;  // the felt fraction of the push
  double mean_force_n = 0.0;                 // measured, over the window
  double mpc_rate_hz = 0.0;                  // mean over the trials
};

/// One seeded trial (the seed varies the gap before the face, the push's speed and force and the
/// hand's stiffness, as the contact trials' seeds do); walk_m: the block's distance beyond the
/// end effector's start, less the gap.
WalkAndPushTrial runWalkAndPushTrial(const ExperimentOptions& options, ControllerMode mode,
                                     std::uint64_t seed, double walk_m = 2.0);
/// options.contact_trials trials from options.seed on.
WalkAndPushResult runWalkAndPush(const ExperimentOptions& options, ControllerMode mode,
                                 double walk_m = 2.0);

std::string walkAndPushTable(const std::vector<WalkAndPushResult>& results);
std::string walkAndPushJson(const std::vector<WalkAndPushResult>& results);

}  // namespace tether
