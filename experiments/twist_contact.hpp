#pragma once
// The twist against a contact: the tool pressed on the block (the steady push), then the hand
// turns the handle steadily about F_h's z (a yaw), so that the contact (the tool tip's friction on
// the face, sliding as the tip turns) holds a torque about the tool point. The operator's target
// carries the handle's orientation (WorldConfig::orientation_target, the MPC's orientation block
// on) and the simulated device has a wrist that renders torque. Scored over the steady twist: the
// rendered torque against the measured one (both about the tool point, robot newton metres), and
// the contact's stability, the force by judgeContact() and the torque by the same growth test.

#include <cstdint>
#include <string>
#include <vector>

#include "experiments/experiments.hpp"

namespace tether {

struct TwistTrial {
  std::uint64_t seed = 0;
  bool contact = false;
  double t_contact = 0.0;
  double window_begin = 0.0, window_end = 0.0;  // the steady twist (trial time)
  // Over the window: the mean |tau| measured one feedback delay earlier and the mean |tau|
  // rendered (robot N m), and their ratio (the felt fraction of the torque).
  double measured_torque_nm = 0.0;
  double rendered_torque_nm = 0.0;
  double rendered_over_measured = 0.0;
  double torque_std_nm = 0.0;     // std of |tau| over the window
  double torque_growth = 0.0;     // detrended std of |tau|, last 0.5 s over the first 0.5 s
  double twist_rate_rad_s = 0.0;  // the hand's intended twist rate
  ContactTrial force;             // the force's figures and judgement over the same window
  bool unstable = false;
  std::string why;
  std::vector<double> t, torque_nm, rendered_nm;  // from 0.2 s before contact to the window's end
};

/// Unstable: the force is (judgeContact(), the steady push's criteria), or |tau|'s detrended
/// oscillation grows (last 0.5 s > 1.5 x the first and > 0.01 N m), or no contact.
void judgeTwist(TwistTrial& trial);
TwistTrial runTwistTrial(const ExperimentOptions& options, ControllerMode mode, std::uint64_t seed);

struct TwistResult {
  ControllerMode mode = ControllerMode::kAugmented;
  double one_way_delay_s = 0.0;
  std::vector<TwistTrial> trials;
  int unstable_trials = 0;
  double mean_rendered_over_measured = 0.0;
  double worst_rendered_over_measured = 0.0;  // the trial farthest from 1
  double mean_measured_torque_nm = 0.0;
};
/// options.contact_trials seeded trials (options.seed + k).
TwistResult runTwist(const ExperimentOptions& options, ControllerMode mode);

/// The table of results (markdown) and its JSON.
std::string twistTableMarkdown(const std::vector<TwistResult>& results);
std::string twistJson(const std::vector<TwistResult>& results);

}  // namespace tether
