#pragma once
// One tick of the operator station at the haptic rate:
//   device.read -> clutch -> coupling x_d, v_d (R_d, omega_d, a_d) in F_r -> F_w with the robot's
//   yaw frame -> send -> newest wrench -> F_w to F_h -> force (and torque) rendering -> passivity
//   layer (one-port at the device, or the operator side of the two-port TDPA) -> device force (and
//   torque).
// The loop never waits on the network; it allocates nothing per tick once running.

#include <cstdint>
#include <optional>
#include <vector>

#include "common/clock.hpp"
#include "common/csv_recorder.hpp"
#include "operator_station/device/base_input.hpp"
#include "operator_station/device/haptic_device.hpp"
#include "operator_station/link/operator_link.hpp"
#include "operator_station/teleop/acceleration_estimate.hpp"
#include "operator_station/teleop/clutch.hpp"
#include "operator_station/teleop/contact_shaping.hpp"
#include "operator_station/teleop/force_rendering.hpp"
#include "operator_station/teleop/position_coupling.hpp"
#include "operator_station/teleop/rate_band.hpp"

namespace tether {

struct HapticLoopParameters {
  double rate_hz = 1000.0;
  ClutchMode clutch_mode = ClutchMode::kHold;
  int clutch_button = 0;
  /// Enable (deadman) button: when >= 0, the operator is coupled and forces are rendered only
  /// while it is held; releasing it drops the clutch and zeroes the force at once.
  int deadman_button = -1;
  /// The hand is on the handle whenever the deadman is (or, with no deadman button, only when
  /// this is set: the simulated operator, who never lets go). The two-port layer credits the
  /// operator's arm's passivity margin only while a hand is on the handle.
  bool hand_always_on = false;
  CouplingParameters coupling;
  /// The robot walks (walk.enabled): x_d stays where the operator left it in F_w while the base
  /// moves, each clutch stroke coupling in the robot's yaw frame of its start (the coupling's
  /// limits are then walk.target_min_robot / target_max_robot about the base at the stroke's
  /// start). Off: the coupling is in the live F_r, x_d moves with the base.
  bool walk = false;
  /// Walking, the operator drives the base (teleop/rate_band.hpp): the device's rate band at its
  /// workspace edge (radius 0: the device's workspace radius), or a second input
  /// (setBaseInput()), which wins while it commands anything. The commanded base motion carries
  /// the target with it (the coupling frame moves and turns with it about the base), so the base
  /// follower walks after it; the band's spring is added to the device force.
  RateBandParameters rate_band;
  double base_yaw_accel_rad_s2 = 1.5;  // the yaw rate's rate limit (the speed's: the band's)
  ForceRenderingParameters rendering;
  // The torque about the tool point, rendered alike (units N m: scale in device N m per robot
  // N m, deadband_n, max_force_n and engage_below_n in N m) on a device that renders torque; its
  // max_force_n is the device's max_torque_nm when the device gives one.
  ForceRenderingParameters torque_rendering = defaultTorqueRendering();
  PassivityLayer passivity = PassivityLayer::kOff;
  // one_port: the device port's controller (and two_port's fallback while the robot sends no
  // energy); two_port: protocol/two_port_passivity.hpp.
  PassivityMethod passivity_method = PassivityMethod::kEnergyBounding;
  double passivity_max_damping_ns_per_m = 20.0;  // the cap of kCappedDamper
  // The one-port layer acts on the torque too, at the device's rotational port (torque times the
  // handle's angular velocity), with the same method; this is its kCappedDamper cap.
  double passivity_max_rotational_damping_nms_per_rad = 0.02;
  TwoPortSettings two_port;
  // two_port: the target along the contact force under delay (teleop/contact_shaping.hpp).
  ContactShapingParameters contact_shaping;
};

/// What one tick saw and did (for the GUI, the recorder and tests).
struct HapticTickState {
  double t_s = 0.0;
  DeviceReading device;
  bool robot_known = false;
  bool clutch_engaged = false;
  bool deadman_held = true;
  TargetCommand target;
  Eigen::Vector3d ee_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();   // newest measured wrench force
  Eigen::Vector3d force_device = Eigen::Vector3d::Zero();  // commanded to the device, F_h
  double feedback_age_s = 0.0;
  RenderingState rendering = RenderingState::kWaitingForFeedback;
  double passivity_energy = 0.0;
  double passivity_damping = 0.0;
  double passivity_rotational_energy = 0.0;  // the one-port layer's, at the rotational port
  Eigen::Vector3d torque_world = Eigen::Vector3d::Zero();   // newest measured torque (tool point)
  Eigen::Vector3d torque_device = Eigen::Vector3d::Zero();  // commanded to the device, F_h
  RenderedForce rendered;    // what the device rendered, as the link publishes it for observers
  BaseCommand base_command;  // walking: what the operator commands the base, F_r
  bool in_rate_band = false;
};

struct HapticLoopCounters {
  std::uint64_t ticks = 0;
  std::uint64_t targets_sent = 0;
  std::uint64_t wrenches_received = 0;
  std::uint64_t clutch_engagements = 0;
  double max_force_n = 0.0;
  double sum_force_n = 0.0;
};

class HapticLoop {
 public:
  HapticLoop(const Clock& clock, HapticDevice& device, OperatorLink& link,
             HapticLoopParameters parameters);

  /// Records every tick to recorder (nullptr: none); the columns are recorderColumns().
  void setRecorder(CsvRecorder* recorder) { recorder_ = recorder; }
  static std::vector<std::string> recorderColumns();

  void tick();

  /// Walking: a second input driving the base (nullptr: none); read every tick, never blocking.
  void setBaseInput(BaseInput* input) { base_input_ = input; }
  /// The rate band, once the device's specs were read (on the first tick); nullopt when off.
  const std::optional<RateBand>& rateBand() const { return rate_band_; }

  const HapticTickState& state() const { return state_; }
  const HapticLoopCounters& counters() const { return counters_; }
  /// Round trips (operator send -> robot applied -> wrench back), newest up to a fixed count.
  const std::vector<TimeNs>& roundTrips() const { return round_trips_; }
  const PassivityController* passivity() const { return passivity_ ? &*passivity_ : nullptr; }
  /// The one-port layer at the device's rotational port (torque, angular velocity).
  const PassivityController* rotationalPassivity() const {
    return rotational_passivity_ ? &*rotational_passivity_ : nullptr;
  }
  const OperatorPortPassivity* twoPort() const { return two_port_ ? &*two_port_ : nullptr; }
  const ForceRenderer& renderer() const { return renderer_; }
  const ForceRenderer& torqueRenderer() const { return torque_renderer_; }
  /// Whether the device renders torque (else the measured torque is dropped, said once).
  bool rendersTorque() const { return renders_torque_; }
  const Transform& robotYawFrame() const { return T_wr_; }
  /// The frame the coupling and the rendering work in: F_r, or walking, F_r at the stroke's start.
  const Transform& couplingFrame() const { return parameters_.walk ? T_coupling_ : T_wr_; }

 private:
  void record();
  bool handOn() const;
  /// On the first tick: whether the device renders torque, and its limit; the rate band's radius.
  void readDeviceSpecs();
  /// Walking: the base command of this tick (the rate band on the hand, or the second input),
  /// and the coupling frame moved by it; hand and hand_v become what the coupling sees.
  void driveBase(TimeNs now, Eigen::Vector3d& hand, Eigen::Vector3d& hand_v);
  /// Once, when the robot's walk.enabled (its wrench says) differs from this station's.
  void sayWalkMismatch();
  /// Steps 4-5 beyond the position: R_d, omega_d and a_d of this tick into state_.target (F_w).
  void coupleOrientation();
  void coupleAcceleration(const TargetRobotFrame& target);
  /// The passivity layer on the device force of this tick (F_h, device newtons).
  Eigen::Vector3d applyPassivity(const Eigen::Vector3d& command, bool new_wrench, TimeNs now);
  /// The torque of this tick (F_h, device N m): rendered, then the two-port layer's rotational
  /// axes (after applyPassivity() took this tick's wrench); zero on a device without torque.
  Eigen::Vector3d renderTorque();
  /// What the device rendered, for observers (F_w, robot units).
  void publishRendered(const Eigen::Vector3d& force, const Eigen::Vector3d& force_cut,
                       const Eigen::Vector3d& torque, const Eigen::Vector3d& torque_cut,
                       TimeNs now);

  const Clock& clock_;
  HapticDevice& device_;
  OperatorLink& link_;
  HapticLoopParameters parameters_;
  double dt_;
  TimeNs t0_;
  ClutchState clutch_;
  PositionCoupling coupling_;
  OrientationCoupling orientation_;
  AccelerationEstimate acceleration_;
  bool said_acceleration_source_ = false;
  bool said_a_saturated_ = false;  // a_d beyond the wire's bound, said once
  bool said_omega_saturated_ = false;
  Eigen::Matrix3d ee_rotation_world_ = Eigen::Matrix3d::Identity();
  ForceRenderer renderer_;
  ForceRenderer torque_renderer_;
  bool specs_read_ = false;  // the device's torque specs, read on the first tick (after open())
  bool renders_torque_ = false;
  bool said_torque_dropped_ = false;
  bool said_torque_unobserved_ = false;
  Eigen::Vector3d torque_cut_ = Eigen::Vector3d::Zero();  // this tick's, device N m
  std::optional<RateBand> rate_band_;
  BaseInput* base_input_ = nullptr;
  BaseCommand base_command_;
  bool said_walk_mismatch_ = false;
  std::optional<PassivityController> passivity_;
  std::optional<PassivityController> rotational_passivity_;
  std::optional<OperatorPortPassivity> two_port_;
  bool warned_unpaired_ = false;
  bool have_last_x_d_ = false;
  Eigen::Vector3d last_x_d_world_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_x_d_world_ = Eigen::Vector3d::Zero();  // the target before the shaping
  CsvRecorder* recorder_ = nullptr;
  Transform T_wr_;
  Transform T_coupling_;  // walking: F_r when the clutch last engaged
  RobotPoseSample pose_;
  WrenchSample wrench_;
  bool have_wrench_ = false;
  std::uint64_t last_echo_seq_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t rendered_seq_ = 0;
  HapticTickState state_;
  HapticLoopCounters counters_;
  std::vector<TimeNs> round_trips_;
  double round_trip_s_ = 0.0;  // smoothed, for the contact shaping (0: none measured yet)
  ContactShaping shaping_;
  std::size_t round_trip_next_ = 0;
  std::vector<double> row_;
};

}  // namespace tether
