#pragma once
// The paper's three experiments in lockstep simulation, every controller mode side by side:
//   1. free-motion tracking: |end-effector - the operator's commanded target| over a smooth random
//      motion (or a CSV trajectory); median, p90, max per mode;
//   2. haptic feedback stability: approach a block and push steadily, several seeded trials per
//      mode; the feedback force's standard deviation over 1.5 s from 0.1 s after first contact,
//      the peak impact force, and whether the trial was unstable (contactUnstable());
//   3. constraint satisfaction: a zig-zag command through the LiDAR cage; the arm's minimum signed
//      distance to the cage and the samples inside it.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "experiments/experiment_world.hpp"
#include "robot_server/teleop/controller_mode.hpp"

namespace tether {

/// How the simulated operator makes contact in the contact trials.
enum class ContactPush {
  /// The paper's trial: the hand moves the handle at the approach speed toward a goal beyond the
  /// block's surface (by push.target_force_n / hand stiffness: the push it means to hold) and
  /// stays there. The hand's goal is past the surface when the tool strikes it, so the force
  /// builds with the loop's own dynamics (impact, then the hold), with no scripted force profile.
  kIntoSurface,
  /// operator.yaml's approach-and-push (the operator station's demo): the hand stops where it
  /// feels contact and ramps a scripted push over push.ramp_s from there.
  kFeltContactRamp
};
const char* toString(ContactPush push);
/// "into_surface" or "felt_contact_ramp"; throws std::invalid_argument naming the choices.
ContactPush parseContactPush(const std::string& name);

/// What the hand does at the surface (ContactPush::kIntoSurface): the passivity sweep's three
/// contact tasks.
enum class ContactTask {
  kSteadyPush,  // into the surface to a goal that means the target force, held, then back
  kTap,         // a quick strike a few millimetres past the face and straight back (an impact)
  kSlide        // pressed as the steady push, then slid along the face (friction) while pressing
};
const char* toString(ContactTask task);
/// "steady_push", "tap" or "slide"; throws std::invalid_argument naming the choices.
ContactTask parseContactTask(const std::string& name);

struct ExperimentOptions {
  std::vector<ControllerMode> modes = {ControllerMode::kBaseline, ControllerMode::kFeedforward,
                                       ControllerMode::kAugmented, ControllerMode::kFullFeedback,
                                       ControllerMode::kOracle};
  std::string robot_config;     // "" : deploy/robot.yaml
  std::string sim_config;       // "" : deploy/sim.yaml
  std::string operator_config;  // "" : deploy/operator.yaml
  std::string trajectory_csv;   // free motion: t,x,y,z[,clutch] in F_h; "": smooth random
  LinkImpairment impairment;
  double mpc_latency_s = 0.014;  // the emulated MPC latency (the paper's 70 Hz)
  std::uint64_t seed = 1;
  double free_motion_s = 20.0;  // operator time of the free-motion run (after the warm-up)
  // The built-in free motion: the smooth random motion of the operator station, faster and wider
  // than operator.yaml's (0.04 m, 0.4 Hz), like the paper's quick random motions.
  double free_motion_amplitude_m = 0.05;  // device, per axis (x 3 coupling: 0.15 m at the robot)
  double free_motion_bandwidth_hz = 1.0;
  double warmup_s = 1.0;  // not scored: the resume blend from the start-up hold
  int contact_trials = 6;
  int walk_trials = 5;  // fetch: seeded random targets up to 2 m away
  ContactPush contact_push = ContactPush::kIntoSurface;
  // into_surface only: after the hold the hand goes back to where it started (free space) and
  // the run goes on contact_release_s past the tool leaving the block (the drift's return).
  bool contact_release = false;
  double contact_release_s = 1.5;
  ContactTask contact_task = ContactTask::kSteadyPush;
  // The contact trials' hand: a person's arm with a varying grip (humanArmHand(), seeded per
  // trial) instead of operator.yaml's hand.
  bool human_arm = false;
  // The device's approach speed of the contact trials (x 3 coupling at the robot); the seeds
  // vary it +-20 %. 0: operator.yaml's push.approach_speed_m_s.
  double contact_approach_speed_m_s = 0.1;
  // The passivity layer: one_port at the operator station's device, two_port at both ends (the
  // robot side of the two-port layer is set to the same).
  PassivityLayer passivity = PassivityLayer::kOff;
};

/// The settings each run starts from (files of the options, quadruped, one MPC thread).
struct BaseSettings {
  ServerSettings server;
  SimSettings sim;
  OperatorSettings op;
};
BaseSettings loadBaseSettings(const ExperimentOptions& options);
/// One run's world: the base settings in the controller mode, the options' passivity layer and
/// link impairments.
WorldConfig baseWorld(const ExperimentOptions& options, ControllerMode mode);

/// The end effector of the robot at its nominal pose, F_w (what the settled robot holds).
Eigen::Vector3d nominalEndEffector(const SimSettings& sim);
/// A signal y(t) over the window [w0, w1]: its samples there, and the detrended standard
/// deviations of the window's first and last half second, with their ratio (last / first: 1 when
/// both are 0, NaN when only the first is) that tells an oscillation that grows.
struct WindowSpread {
  std::vector<double> values;
  double first = 0.0;
  double last = 0.0;
  double growth = 1.0;
};
WindowSpread windowSpread(const std::vector<double>& t, const std::vector<double>& y, double w0,
                          double w1);
/// Detrended (least-squares line removed) standard deviation of y over x on [begin, end).
double detrendedStd(const std::vector<double>& x, const std::vector<double>& y, std::size_t begin,
                    std::size_t end);

/// Quantile q in [0, 1] of values (linear interpolation between order statistics); NaN if empty.
double quantile(std::vector<double> values, double q);
/// Standard deviation (population) of values; 0 for fewer than two.
double standardDeviation(const std::vector<double>& values);

// ---- 1. free motion ----
struct FreeMotionResult {
  ControllerMode mode = ControllerMode::kAugmented;
  double median_error_m = 0.0, p90_error_m = 0.0, max_error_m = 0.0;
  std::vector<double> t, errors;           // the scored samples
  std::vector<Eigen::Vector3d> x_cmd, ee;  // F_w, at the same samples
  std::vector<Eigen::Vector3d> force;      // the contact force fed back (nothing touches: F/T
                                           // residue of the tool's inertia), F_w
  std::vector<double> drift;               // |two-port drift| (0 when the layer is off)
  std::uint64_t holds = 0;                 // server holds during the run
  std::uint64_t fade_ticks = 0;            // operator feedback watchdog ticks
  bool left_running = false;               // the server left running at some point
  double rtt_median_s = 0.0;               // operator round trip (target -> echo)
  double up_loss_ratio = 0.0;              // targets the up link lost
};
FreeMotionResult runFreeMotion(const ExperimentOptions& options, ControllerMode mode);

// ---- 2. contact ----
/// The block of the contact experiment (the experiment's own SimSettings): a tall block whose
/// face stands `gap_m` ahead of the settled end effector, so the operator's horizontal push (F_h
/// +x, the operator.yaml push) reaches it within the device's travel.
struct ContactScene {
  double gap_m = 0.08;
  Eigen::Vector3d size = Eigen::Vector3d(0.2, 0.8, 1.2);
};

struct ContactTrial {
  std::uint64_t seed = 0;
  bool contact = false;  // the tool touched the block
  double t_contact = 0.0;
  double force_std_n = 0.0;   // |f| over [t_contact + 0.1, t_contact + 1.6]
  double peak_force_n = 0.0;  // max |f| from t_contact to the window's end
  double mean_force_n = 0.0;  // over the window
  int contact_losses = 0;     // separations of >= 10 ms inside the window
  double growth_ratio = 0.0;  // oscillation (detrended std) last 0.5 s / first 0.5 s
  // Beside the headline std: the detrended std of |f| over the hold, [t_contact + 0.6,
  // t_contact + 1.6] (the oscillation left once the impact is over).
  double hold_std_n = 0.0;
  bool unstable = false;
  std::string why;                 // the criterion that fired
  std::vector<double> t, force_n;  // from 0.2 s before contact to the window's end
  std::vector<double> rendered_n;  // |force rendered to the operator| (robot newtons), same t
  std::vector<double> drift_m;     // |two-port drift| (operator's target - applied), same t
  std::uint64_t holds = 0;
  // The passivity layer (when on): its observed port energy's minimum (sampled at the server
  // ticks), the energy it kept the port from releasing and the haptic ticks it acted on.
  double min_passivity_energy_j = 0.0;
  double passivity_dissipated_j = 0.0;
  std::uint64_t passivity_active_ticks = 0;
  // Transparency: the median over the window of |rendered - measured one feedback delay
  // earlier| / measured (samples with a measured force above 1 N); NaN when none.
  double transparency = 0.0;
  // The two-port layer's drift (operator's target as received - applied): its largest over the
  // trial, and (contact_release) 1 s after the tool left the block (NaN when it never left).
  double drift_max_m = 0.0;
  double drift_after_release_m = 0.0;
  bool released = false;  // contact_release: the tool left the block after the hold
  // The task's scored window [window_begin, window_end] (s, trial time; both 0: [t_contact + 0.1,
  // t_contact + 1.6]): the steady push's, the tap's strike, the slide's stroke along the face.
  ContactTask task = ContactTask::kSteadyPush;
  double window_begin = 0.0, window_end = 0.0;
  // Over the window: the mean rendered force over the mean measured one (the felt fraction; the
  // steady push from t_contact + 0.5 on, after the impact), and the largest drift.
  double rendered_over_measured = 0.0;
  double drift_pressing_m = 0.0;
  int strikes = 0;  // tap: separate contacts of >= 10 ms within 1 s of the first
};
/// Unstable: contact lost repeatedly (>= 2 separations of >= 10 ms in the window), or a growing
/// oscillation (detrended std of |f| over the window's last 0.5 s > 1.5 x the first 0.5 s and
/// > 0.5 N), or the server left running (posture hold, damping), or no contact at all.
ContactTrial runContactTrial(const ExperimentOptions& options, ControllerMode mode,
                             std::uint64_t seed, const ContactScene& scene = {});
/// The scored window of a trial (window_begin/end, or the default after t_contact).
std::pair<double, double> contactWindow(const ContactTrial& trial);
/// Applies the instability criterion to a trial's window (exposed for tests). A tap is unstable
/// when it strikes more than twice (the strike and one rebound); a slide when it loses contact
/// (its force changes along the stroke by design, so the growth test is the held push's alone).
void judgeContact(ContactTrial& trial);
/// A trial's figures once its contact came (trial.t_contact, task and window set): the force
/// trace from 0.2 s before it, transparency, the felt fraction, drift, separations, then
/// judgeContact (and unstable when the server left running after the contact).
void scoreContactWindow(ExperimentWorld& world, const ExperimentOptions& options,
                        ContactTrial& trial);

struct ContactResult {
  ControllerMode mode = ControllerMode::kAugmented;
  std::vector<ContactTrial> trials;
  double mean_force_std_n = 0.0;
  double mean_hold_std_n = 0.0;
  int unstable_trials = 0;
  double peak_force_n = 0.0;  // over the trials
};
ContactResult runContact(const ExperimentOptions& options, ControllerMode mode);

// ---- 3. constraint ----
struct ConstraintResult {
  ControllerMode mode = ControllerMode::kAugmented;
  double min_distance_m = 0.0;
  int samples_inside = 0;  // samples with a collision sphere inside the cage (distance < 0)
  std::size_t samples = 0;
  double min_target_distance_m = 0.0;  // the commanded target's own clearance (it goes through)
  std::vector<double> t, distance;
  std::vector<Eigen::Vector3d> x_cmd, ee;  // F_w
};
ConstraintResult runConstraint(const ExperimentOptions& options, ControllerMode mode);

}  // namespace tether
