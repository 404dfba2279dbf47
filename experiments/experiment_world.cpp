#include "experiments/experiment_world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "operator_station/device/device_factory.hpp"

namespace tether {

ExperimentWorld::ExperimentWorld(WorldConfig config)
    : config_(std::move(config)), clock_(kNsPerSecond) {
  robot_ = std::make_unique<InProcessRobot>(config_.sim, clock_);
  server_ = std::make_unique<TeleopServer>(config_.server, *robot_, clock_, ClockMode::kLockstep);
  link_ = std::make_unique<InProcessLink>(clock_, *server_, config_.impairment,
                                          config_.server.status_rate_hz);
  sim_period_ = static_cast<TimeNs>(std::llround(robot_->world().timeStep() * 1e9));
  haptic_period_ = static_cast<TimeNs>(std::llround(1e9 / config_.op.loop.rate_hz));
  next_sim_ = clock_.now() + sim_period_;
  next_tick_ = clock_.now();
  robot_->publishState();

  if (config_.record_cage) {
    // The cylinder on lidar_cage and the spheres of the robot's profile, as the MPC's
    // SelfCollisionConstraint has them (robot_server/teleop/legged_model.cpp).
    const RobotProfile& robot = config_.server.robot->profile();
    const CollisionObstacle* cage = nullptr;
    for (const CollisionObstacle& o : robot.collision_obstacles) {
      if (o.link == "lidar_cage" && o.kind == CollisionObstacle::Kind::kCylinder) cage = &o;
    }
    if (cage == nullptr || robot.collision_spheres.empty()) {
      throw std::invalid_argument("experiments: the robot's profile (" + robot.profile_path +
                                  ") has no cylinder on lidar_cage or no spheres: the cage "
                                  "experiment needs the shipped quadruped's");
    }
    base_link_ = robot.base_link;
    const Transform base = robot_->world().linkPose(base_link_);
    cage_.center = base.inverse().transformPoint(
        (robot_->world().linkPose(cage->link) * cage->link_to_shape).translation);
    cage_.radius = cage->size.x();
    cage_.half_height = 0.5 * cage->size.z();
    for (const CollisionSphere& s : robot.collision_spheres) {
      sphere_links_.push_back(s.link);
      sphere_radii_.push_back(s.radius);
    }
    sphere_radius_ = robot.collision_spheres.front().radius;  // the end effector's
  }

  // The robot alone first: the first policy arrives and the stance settles.
  if (config_.settle_s > 0) advance(clock_.now() + secondsToNs(config_.settle_s), nullptr, nullptr);

  // The operator takes the handle.
  DeviceRequest request;
  request.spec = "sim";
  if (config_.human_factory) config_.human = config_.human_factory(*this);
  request.human = config_.human;
  device_ = makeDevice(clock_, config_.op, std::move(request));
  device_->open();
  HapticLoopParameters loop = config_.op.loop;
  loop.hand_always_on = config_.human != nullptr;
  loop_ = std::make_unique<HapticLoop>(clock_, *device_, *link_, loop);
  if (config_.orientation_target) {
    ee_rotation_at_start_ = robot_->world().linkPose(ee_link_).rotation;
    link_->setTargetCompletion([this](tether_TeleopTarget& t) { completeTarget(t); });
  }
  start_ = clock_.now();
  next_haptic_ = start_;
  holds_at_start_ = server_->counters().holds;
  samples_.reserve(static_cast<std::size_t>(config_.expected_s * 1e9 / server_->tickPeriod()) + 16);
}

ExperimentWorld::~ExperimentWorld() {
  if (device_) device_->close();
}

Eigen::Vector3d ExperimentWorld::worldToRobotFrame(const Eigen::Vector3d& p_world) const {
  return worldToRobotPoint(yawFrame(robot_->world().linkPose(base_link_)), p_world);
}

double ExperimentWorld::now() const {
  return nsToSeconds(clock_.now() - start_);
}

std::uint64_t ExperimentWorld::holdsSinceStart() const {
  return server_->counters().holds - holds_at_start_;
}

double ExperimentWorld::cageDistance() const {
  if (sphere_links_.empty()) return std::numeric_limits<double>::quiet_NaN();
  const SimWorld& world = robot_->world();
  const Transform base_inv = world.linkPose(base_link_).inverse();
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sphere_links_.size(); ++i) {
    const Eigen::Vector3d p = base_inv.transformPoint(world.linkPose(sphere_links_[i]).translation);
    d = std::min(d, signedDistance(cage_, p, nullptr) - sphere_radii_[i]);
  }
  return d;
}

double ExperimentWorld::cageDistanceOf(const Eigen::Vector3d& p_world) const {
  if (sphere_links_.empty()) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d p = robot_->world().linkPose(base_link_).inverse().transformPoint(p_world);
  return signedDistance(cage_, p, nullptr) - sphere_radius_;
}

void ExperimentWorld::run(double seconds) {
  advance(clock_.now() + secondsToNs(seconds), nullptr, nullptr);
}

bool ExperimentWorld::runUntil(double max_seconds,
                               const std::function<bool(const WorldSample&)>& stop) {
  bool stopped = false;
  advance(clock_.now() + secondsToNs(max_seconds), &stop, &stopped);
  return stopped;
}

void ExperimentWorld::advance(TimeNs end, const std::function<bool(const WorldSample&)>* stop,
                              bool* stopped) {
  constexpr TimeNs kNever = std::numeric_limits<TimeNs>::max();
  while (true) {
    TimeNs next = std::min(next_sim_, next_tick_);
    if (loop_) next = std::min(next, next_haptic_);
    if (const std::optional<TimeNs> due = link_->nextDue()) next = std::min(next, *due);
    if (next > end || next == kNever) break;
    clock_.set(std::max(next, clock_.now()));
    // Same instant: the operator sends, the link delivers, the server ticks, the physics steps.
    if (loop_ && next == next_haptic_) {
      loop_->tick();
      if (loop_->state().rendering == RenderingState::kFading) ++fade_ticks_;
      next_haptic_ += haptic_period_;
    }
    link_->deliverTargets();
    if (next == next_tick_) {
      server_->tick();
      link_->afterServerTick();
      next_tick_ += server_->tickPeriod();
      if (loop_) {
        record();
        if (stop && (*stop)(samples_.back())) {
          *stopped = true;
          if (next == next_sim_) {
            robot_->step();
            next_sim_ += sim_period_;
          }
          return;
        }
      }
    }
    if (next == next_sim_) {
      robot_->step();
      next_sim_ += sim_period_;
    }
  }
  if (clock_.now() < end) clock_.set(end);
}

void ExperimentWorld::completeTarget(tether_TeleopTarget& target) const {
  const DeviceReading& d = loop_->state().device;
  const Eigen::Matrix3d R_wh =
      loop_->robotYawFrame().rotation * config_.op.loop.coupling.device_to_robot;
  const Eigen::Matrix3d R_h = d.orientation.normalized().toRotationMatrix();
  const Eigen::Quaterniond R_d(R_wh * R_h * R_wh.transpose() * ee_rotation_at_start_);
  const Eigen::Vector3d omega_d = R_wh * d.angular_velocity_rad_s;
  target.has_orientation = true;
  target.orientation_d[0] = R_d.w();
  target.orientation_d[1] = R_d.x();
  target.orientation_d[2] = R_d.y();
  target.orientation_d[3] = R_d.z();
  for (int i = 0; i < 3; ++i) target.omega_d[i] = omega_d(i);
}

void ExperimentWorld::record() {
  const TickRecord& tick = server_->lastTick();
  const HapticTickState& op = loop_->state();
  WorldSample s;
  s.t = now();
  s.x_cmd = op.target.x_d_world;
  s.x_applied = tick.x_d;
  const auto ee = robot_->world().linkPose(ee_link_);
  s.ee_true = ee.translation;
  s.R_ee_true = ee.rotation;
  s.has_orientation = op.target.has_orientation;
  if (s.has_orientation) s.R_cmd = op.target.orientation_d_world.toRotationMatrix();
  const tether_WrenchFeedback& w = server_->wrench();
  s.force = Eigen::Vector3d(w.force_world[0], w.force_world[1], w.force_world[2]);
  s.force_device = op.force_device;
  s.force_rendered_world =
      deviceToWorldVector(loop_->robotYawFrame(), config_.op.loop.coupling.device_to_robot,
                          op.force_device) /
      config_.op.loop.rendering.scale;
  s.drift = Eigen::Vector3d(w.target_drift[0], w.target_drift[1], w.target_drift[2]);
  s.torque = Eigen::Vector3d(w.torque_world[0], w.torque_world[1], w.torque_world[2]);
  const double torque_scale = config_.op.loop.torque_rendering.scale;
  if (torque_scale > 0) {
    s.torque_rendered_world =
        deviceToWorldVector(loop_->robotYawFrame(), config_.op.loop.coupling.device_to_robot,
                            op.torque_device) /
        torque_scale;
  }
  s.mode = tick.mode;
  s.operator_known = op.robot_known;
  s.clutch = op.clutch_engaged;
  s.tool_contact = robot_->world().state().ft_in_contact;
  if (config_.record_cage) s.cage_distance = cageDistance();
  samples_.push_back(s);
}

}  // namespace tether
