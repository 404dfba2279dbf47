#pragma once
// One process holding the whole system in lockstep on one SimClock: the simulated robot
// (InProcessRobot, physics 1 kHz), the robot server (WBC 400 Hz, the MPC triggered in lockstep
// with its emulated latency), the operator station (HapticLoop 1 kHz on the simulated device held
// by the human-operator model) and the in-process link between them with its impairments. Events
// run in time order; one sample per server tick is recorded (ground truth from the simulator).
//
//   ExperimentWorld world(config);    // builds, lets the robot settle, hands the device over
//   world.run(10.0);                  // or runUntil(max_s, stop)
//   for (const WorldSample& s : world.samples()) ...

#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "experiments/inprocess_link.hpp"
#include "operator_station/device/haptic_device.hpp"
#include "operator_station/human/human_operator.hpp"
#include "operator_station/loop/haptic_loop.hpp"
#include "operator_station/operator_settings.hpp"
#include "protocol/impairment.hpp"
#include "robot_server/server/server_settings.hpp"
#include "robot_server/server/teleop_server.hpp"
#include "robot_server/teleop/legged_constraints.hpp"
#include "sim_robot/inprocess_robot.hpp"
#include "sim_robot/sim_config.hpp"

namespace tether {

struct WorldConfig {
  ServerSettings server;  // server.teleop.mpc.mode: the controller mode
  SimSettings sim;
  OperatorSettings op;
  std::shared_ptr<HumanOperatorModel> human;  // holds the simulated device; null: nobody
  /// When set, builds the human after the settle period instead (a motion placed relative to the
  /// settled robot); its result replaces `human`.
  std::function<std::shared_ptr<HumanOperatorModel>(const class ExperimentWorld&)> human_factory;
  LinkImpairment impairment;
  double settle_s = 0.5;     // the robot alone (no operator) before the handle is taken
  bool record_cage = false;  // the arm's clearance to the LiDAR cage per sample
  double expected_s = 30.0;  // run time to reserve samples for (beyond it they still record)
  /// The operator's target carries the handle's orientation (the twist experiments): the end
  /// effector's orientation when the operator took the handle, turned as the handle has turned
  /// since (F_h to F_w by the loop's yaw frame and coupling), and the handle's angular velocity.
  bool orientation_target = false;
};

/// One server tick. Positions and forces in F_w.
struct WorldSample {
  double t = 0.0;                                       // s since the operator took the handle
  Eigen::Vector3d x_cmd = Eigen::Vector3d::Zero();      // the operator's newest x_d, as sent
  Eigen::Vector3d x_applied = Eigen::Vector3d::Zero();  // the target the server applied
  Eigen::Vector3d ee_true = Eigen::Vector3d::Zero();    // the simulator's end-effector
  // The orientations: the operator's newest R_d as sent (the identity while it sends none) and
  // the simulator's end effector.
  Eigen::Matrix3d R_cmd = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_ee_true = Eigen::Matrix3d::Identity();
  bool has_orientation = false;                     // the operator sends an orientation
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // F/T contact force fed back (tool removed)
  Eigen::Vector3d force_device = Eigen::Vector3d::Zero();  // rendered on the handle (F_h)
  // The rendered force in robot newtons and F_w (force_device / rendering scale, rotated).
  Eigen::Vector3d force_rendered_world = Eigen::Vector3d::Zero();
  // The two-port layer: the operator's target as the robot received it - the applied one.
  Eigen::Vector3d drift = Eigen::Vector3d::Zero();
  // The torque about the tool point fed back, and the one rendered in robot newton metres and F_w
  // (zero on a device without torque).
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_rendered_world = Eigen::Vector3d::Zero();
  ServerMode mode = ServerMode::kHold;
  bool operator_known = false;  // the haptic loop knows the robot (targets flow)
  bool clutch = false;
  bool tool_contact = false;  // the simulator: something touches the links beyond the F/T sensor
  double cage_distance = std::numeric_limits<double>::quiet_NaN();  // m, < 0: inside
};

class ExperimentWorld {
 public:
  explicit ExperimentWorld(WorldConfig config);
  ~ExperimentWorld();
  ExperimentWorld(const ExperimentWorld&) = delete;
  ExperimentWorld& operator=(const ExperimentWorld&) = delete;

  /// Advances the whole system by seconds.
  void run(double seconds);
  /// Advances until stop(newest sample) is true (checked every server tick) or max_seconds pass;
  /// returns whether stop fired.
  bool runUntil(double max_seconds, const std::function<bool(const WorldSample&)>& stop);

  const std::vector<WorldSample>& samples() const { return samples_; }
  double now() const;  // s since the operator took the handle
  TeleopServer& server() { return *server_; }
  InProcessRobot& robot() { return *robot_; }
  const InProcessLink& link() const { return *link_; }
  const HapticLoop& haptic() const { return *loop_; }
  const HumanOperatorModel* human() const { return config_.human.get(); }
  const SimWorld& simWorld() const { return robot_->world(); }
  /// A world point in the robot's yaw frame F_r (origin at the base), as the coupling uses it.
  Eigen::Vector3d worldToRobotFrame(const Eigen::Vector3d& p_world) const;
  const WorldConfig& config() const { return config_; }
  /// Server holds entered since the operator took the handle (the target deadline watchdog,
  /// clutch releases).
  std::uint64_t holdsSinceStart() const;
  /// Ticks the haptic loop rendered no force because its feedback watchdog faded it out.
  std::uint64_t feedbackFadeTicks() const { return fade_ticks_; }
  /// The smallest clearance now of the arm's collision spheres to the LiDAR cage (the MPC's
  /// SelfCollisionConstraint points and cylinder, evaluated on the simulator's ground truth).
  double cageDistance() const;
  /// The same clearance for a sphere of the same radius at a world point (e.g. the target).
  double cageDistanceOf(const Eigen::Vector3d& p_world) const;

 private:
  void advance(TimeNs end, const std::function<bool(const WorldSample&)>* stop, bool* stopped);
  void record();
  /// The orientation target of a target leaving now (WorldConfig::orientation_target).
  void completeTarget(tether_TeleopTarget& target) const;

  WorldConfig config_;
  SimClock clock_;
  std::unique_ptr<InProcessRobot> robot_;
  std::unique_ptr<TeleopServer> server_;
  std::unique_ptr<InProcessLink> link_;
  std::unique_ptr<HapticDevice> device_;
  std::unique_ptr<HapticLoop> loop_;
  TimeNs sim_period_ = 0, haptic_period_ = 0;
  TimeNs next_sim_ = 0, next_tick_ = 0, next_haptic_ = 0;
  TimeNs start_ = 0;  // the operator took the handle
  std::uint64_t holds_at_start_ = 0;
  std::uint64_t fade_ticks_ = 0;
  std::vector<WorldSample> samples_;
  Eigen::Matrix3d ee_rotation_at_start_ = Eigen::Matrix3d::Identity();  // F_w
  // Cage geometry (base frame) and the arm's sphere links.
  BaseCylinder cage_;
  std::vector<std::string> sphere_links_;
  std::vector<double> sphere_radii_;
  std::string ee_link_ = "ee", base_link_ = "base";  // no allocation per sample
  double sphere_radius_ = 0.0;  // the first sphere's (the end effector's), for a target point
};

}  // namespace tether
