#pragma once
// From the robot's measured force (already in the device frame F_h) to the force the device
// renders: scale, first-order low-pass, deadband, saturation at the device's limit, a start-up
// ramp that engages only once the force to render is small, and a watchdog that fades the force
// to zero when feedback stops. Non-finite forces never reach the device.

#include <cstdint>

#include <Eigen/Core>

namespace tether {

struct ForceRenderingParameters {
  double scale = 0.15;              // device newtons per robot newton
  double lowpass_cutoff_hz = 30.0;  // 0 disables the filter
  double deadband_n = 0.2;          // forces below this (after scaling) are not rendered
  double max_force_n = 12.0;        // the device's limit
  double engage_below_n = 1.0;      // start-up: forces engage only when smaller than this (after a
                                    // feedback dropout the ramp alone re-engages: a steady push
                                    // would otherwise never come back)
  double ramp_s = 0.5;              // then ramp in over this time
  double feedback_timeout_s = 0.1;  // watchdog: feedback older than this fades out
  double fade_s = 0.2;
};

/// The torque's rendering (the same chain, in N m): scale 0.15 device N m per robot N m, deadband
/// 0.002 N m, saturated at 0.5 N m, engaged below 0.05 N m.
ForceRenderingParameters defaultTorqueRendering();

enum class RenderingState {
  kWaitingForFeedback,
  kWaitingForSmallForce,
  kRamping,
  kActive,
  kFading
};
const char* toString(RenderingState state);

class ForceRenderer {
 public:
  explicit ForceRenderer(ForceRenderingParameters parameters);

  /// One tick of length dt at time now_s. force_device is the newest measured force in F_h
  /// (robot newtons, before scaling), feedback_age_s how old it is (infinity when none ever came).
  const Eigen::Vector3d& update(double dt, const Eigen::Vector3d& force_device,
                                double feedback_age_s);

  const Eigen::Vector3d& output() const { return output_; }
  RenderingState state() const { return state_; }
  /// Current gain of ramp and fade together, in [0, 1].
  double gain() const { return gain_; }
  std::uint64_t nonFiniteInputs() const { return non_finite_; }
  const ForceRenderingParameters& parameters() const { return parameters_; }

 private:
  ForceRenderingParameters parameters_;
  RenderingState state_ = RenderingState::kWaitingForFeedback;
  Eigen::Vector3d filtered_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d output_ = Eigen::Vector3d::Zero();
  double gain_ = 0.0;
  bool engaged_once_ = false;  // after the first engagement a dropout re-engages by the ramp alone
  std::uint64_t non_finite_ = 0;
};

/// How the passivity controller acts on the device force.
enum class PassivityMethod {
  /// Energy bounding (the default): the observed port energy E never goes below zero. Each tick
  /// the component of the force along the velocity is limited so that the port releases at most
  /// the energy it has absorbed: f . v <= E / dT. Only that component shrinks (towards, never past,
  /// zero), so the force's magnitude never grows and no damping cap is needed.
  kEnergyBounding,
  /// The classic passivity controller (Hannaford and Ryu): while E < 0 a variable damper
  /// alpha <= max_damping subtracts alpha v; against a strongly active port the cap is reached and
  /// E stays negative.
  kCappedDamper,
  /// Observes only: the force passes unchanged.
  kObserveOnly
};
const char* toString(PassivityMethod method);

/// Time-domain passivity observer and controller at the device port. The observer integrates
/// E(k) = dT sum f_port . v with f_port = -f_device, the force the hand puts into the rendering
/// port (E < 0: the port, i.e. link, robot and environment seen through the rendering, has
/// produced energy). The controller (PassivityMethod) changes the commanded force so that E stays
/// >= 0; E is observed with the force actually commanded.
class PassivityController {
 public:
  /// max_damping_ns_per_m is the damper's cap of kCappedDamper; the energy bounding needs none.
  PassivityController(double dt, double max_damping_ns_per_m,
                      PassivityMethod method = PassivityMethod::kEnergyBounding);

  /// Returns the device force to command, given the force the renderer wants and the velocity.
  Eigen::Vector3d update(const Eigen::Vector3d& force_device, const Eigen::Vector3d& velocity);

  double energy() const { return energy_; }
  /// The equivalent damping of this tick's correction: the commanded force is the wanted force
  /// minus damping() x velocity (0 when the controller did not act).
  double damping() const { return alpha_; }
  /// Energy the controller kept the port from releasing (sum of dT alpha |v|^2).
  double dissipated() const { return dissipated_; }
  std::uint64_t activeTicks() const { return active_ticks_; }
  PassivityMethod method() const { return method_; }

 private:
  double dt_;
  double max_damping_;
  PassivityMethod method_;
  double energy_ = 0.0;
  double alpha_ = 0.0;
  double dissipated_ = 0.0;
  std::uint64_t active_ticks_ = 0;
};

}  // namespace tether
