#include "robot_server/teleop/teleop_settings.hpp"

#include <cmath>
#include <stdexcept>

#include "common/settings_table.hpp"

namespace tether {
namespace {

bool positiveInt(int v) {
  return v > 0;
}

Eigen::Vector3d readWeights(const ConfigNode& node, const std::string& key,
                            const Eigen::Vector3d& fallback) {
  if (!node.has(key)) return fallback;
  const Eigen::Vector3d w = node.get<Eigen::Vector3d>(key);
  if ((w.array() < 0.0).any()) node.fail(key, "must be >= 0 component-wise");
  return w;
}

RelaxedBarrier readBarrier(const ConfigNode& node, const std::string& key,
                           const RelaxedBarrier& fallback) {
  const ConfigNode b = node.childOr(key);
  RelaxedBarrier out;
  out.mu = b.getOr<double>("mu", fallback.mu, positive, "must be > 0");
  out.delta = b.getOr<double>("delta", fallback.delta, positive, "must be > 0");
  return out;
}

// Keys that name parts of one robot: they moved to its profile (common/model/robot_profile.hpp).
constexpr const char* kProfileKeys[][2] = {
    {"urdf", "server.urdf"},
    {"ee_frame", "end_effector"},
    {"friction_coefficient", "friction"},
    {"ee_collision_radius", "self_collision.spheres"},
    {"cage_radius", "self_collision.obstacles"},
    {"cage_height", "self_collision.obstacles"},
    {"base_box_size", "self_collision.obstacles"},
};

void refuseProfileKeys(const ConfigNode& node) {
  for (const auto& [key, moved] : kProfileKeys) {
    if (node.has(key)) {
      node.fail(key, std::string("describes the robot: it moved to the robot profile (") + moved +
                         "; see README \"Your robot\")");
    }
  }
}

void readTask(const ConfigNode& node, EndEffectorTaskSettings& task) {
  refuseProfileKeys(node);
  task.ee_position_weight = readWeights(node, "ee_position_weight", task.ee_position_weight);
  task.ee_position_target_weight =
      readWeights(node, "ee_position_target_weight", task.ee_position_target_weight);
  // All zero (the switch off) or all positive: a zero axis would drop that axis's position cost
  // while the operator sends an orientation, where zero means "as ee_position_weight".
  const Eigen::Vector3d& w = task.ee_position_target_weight;
  if (w.any() && !(w.array() > 0.0).all()) {
    node.fail(
        "ee_position_target_weight",
        "must be all zero (as ee_position_weight) or all > 0 (got " + describeSetting(w) + ")");
  }
  task.ee_orientation_weight = node.getOr<double>(
      "ee_orientation_weight", task.ee_orientation_weight, nonNegative, "must be >= 0");
  task.joint_posture_weight = node.getOr<double>("joint_posture_weight", task.joint_posture_weight,
                                                 nonNegative, "must be >= 0");
  task.joint_velocity_weight = node.getOr<double>(
      "joint_velocity_weight", task.joint_velocity_weight, positive, "must be > 0");
  task.limit_barrier = readBarrier(node, "limit_barrier", task.limit_barrier);
}

/// The orientation cost's weight while the operator sends an orientation (0: the task's
/// ee_orientation_weight whatever the operator sends).
double readOrientationTargetWeight(const ConfigNode& node) {
  return node.getOr<double>("ee_orientation_target_weight", 0.0, nonNegative, "must be >= 0");
}

}  // namespace

int TeleopMpcSettings::numNodes() const {
  return static_cast<int>(std::lround(horizon / node_spacing));
}

MpcSettings TeleopMpcSettings::toMpcSettings() const {
  MpcSettings out;
  out.solver.horizon = horizon;
  out.solver.num_nodes = numNodes();
  out.solver.max_iterations = std::max(iterations_per_call, cold_start_iterations);
  out.solver.num_threads = threads;
  out.iterations_per_call = iterations_per_call;
  out.cold_start_iterations = cold_start_iterations;
  return out;
}

TeleopSettings readTeleopSettings(const ConfigNode& root) {
  TeleopSettings s;
  const ConfigNode mpc = root.child("mpc");
  const std::string mode = mpc.get<std::string>("mode");
  try {
    s.mpc.mode = parseControllerMode(mode);
  } catch (const std::invalid_argument& e) {
    mpc.fail("mode", e.what());
  }
  s.mpc.horizon = mpc.get<double>("horizon", positive, "must be > 0");
  s.mpc.node_spacing = mpc.get<double>(
      "node_spacing", [&](double v) { return v > 0.0 && v <= s.mpc.horizon; },
      "must be in (0, mpc.horizon]");
  s.mpc.iterations_per_call =
      mpc.getOr<int>("iterations_per_call", s.mpc.iterations_per_call, positiveInt, "must be > 0");
  s.mpc.cold_start_iterations = mpc.getOr<int>("cold_start_iterations", s.mpc.cold_start_iterations,
                                               positiveInt, "must be > 0");
  s.mpc.threads = mpc.getOr<int>("threads", s.mpc.threads, positiveInt, "must be > 0");
  s.mpc.oracle_iterations =
      mpc.getOr<int>("oracle_iterations", s.mpc.oracle_iterations, positiveInt, "must be > 0");

  TargetExtensions augment;
  augment.acceleration = mpc.getOr<bool>("augment_acceleration", false);
  augment.orientation = mpc.getOr<bool>("augment_orientation", true);
  augment.acceleration_decay_s = mpc.getOr<double>("acceleration_decay_s", 0.1, nonNegative,
                                                   "must be >= 0 (0: a_d held over the horizon)");

  const ConfigNode arm = root.childOr("arm");
  readTask(arm, s.arm.task);
  s.arm.task.augment = augment;
  s.arm.task.augment.orientation_target_weight = readOrientationTargetWeight(arm);

  const ConfigNode legged = root.childOr("legged_manipulator");
  readTask(legged, s.legged.task);
  s.legged.task.augment = augment;
  s.legged.task.augment.orientation_target_weight = readOrientationTargetWeight(legged);
  s.legged.contact_force_weight = legged.getOr<double>(
      "contact_force_weight", s.legged.contact_force_weight, positive, "must be > 0");
  s.legged.base_position_weight = legged.getOr<double>(
      "base_position_weight", s.legged.base_position_weight, nonNegative, "must be >= 0");
  s.legged.base_orientation_weight = legged.getOr<double>(
      "base_orientation_weight", s.legged.base_orientation_weight, nonNegative, "must be >= 0");
  s.legged.momentum_weight = legged.getOr<double>("momentum_weight", s.legged.momentum_weight,
                                                  nonNegative, "must be >= 0");
  s.legged.friction_barrier = readBarrier(legged, "friction_barrier", s.legged.friction_barrier);
  s.legged.collision_barrier = readBarrier(legged, "collision_barrier", s.legged.collision_barrier);
  s.legged.collision_margin = legged.getOr<double>("collision_margin", s.legged.collision_margin,
                                                   nonNegative, "must be >= 0");
  GaitSettings& gait = s.legged.gait;
  if (legged.has("gait")) {
    const std::string name = legged.get<std::string>("gait");
    try {
      gait.type = parseGaitType(name);
    } catch (const std::invalid_argument& e) {
      legged.fail("gait", e.what());
    }
  }
  readValidated(legged, GaitSettings::table(), gait);
  return s;
}

}  // namespace tether
