#include "experiments/contact_tasks.hpp"

#include <algorithm>

namespace tether {
namespace {

// The steady push and the slide hold their goal this long after reaching it, then go back.
constexpr double kHoldAfterGoal = 2.0;
constexpr double kBack = 0.5;  // s to go back to the start
// The tap: a strike this far past the face (device), at 1.5 x the approach speed, then back.
constexpr double kTapDepth = 0.012;
constexpr double kTapSpeedFactor = 1.5;
constexpr double kTapBack = 0.25;
constexpr double kTapStart = 1.0;  // s still first: the robot has settled under the operator
// The slide: 0.5 s pressed, then this far along the face (device) in kSlideS, then 0.3 s still.
constexpr double kSlidePause = 0.5;
constexpr double kSlideLength = 0.03;
constexpr double kSlideS = 1.0;
constexpr double kSlideRest = 0.3;

double tGoal(const ContactTaskGeometry& g) {
  return g.goal_m / g.speed_m_s;
}

}  // namespace

SeededPush seededPush(const ExperimentOptions& options, const WorldConfig& config, Random& rng,
                      std::uint64_t seed) {
  SeededPush out{config.op.push, options.human_arm ? humanArmHand(seed) : config.op.hand};
  if (options.contact_approach_speed_m_s > 0)
    out.push.approach_speed_m_s = options.contact_approach_speed_m_s;
  out.push.approach_speed_m_s *= 0.8 + 0.4 * rng.uniform();
  out.push.target_force_n *= 0.8 + 0.4 * rng.uniform();
  out.hand.stiffness_n_per_m *= 0.9 + 0.2 * rng.uniform();
  return out;
}

void placeBlock(WorldConfig& config, const ContactScene& scene, double face_x) {
  const Eigen::Vector3d ee0 = nominalEndEffector(config.sim);
  config.sim.block_enabled = true;
  config.sim.block.size = scene.size;
  config.sim.block.position_world =
      Eigen::Vector3d(face_x + 0.5 * scene.size.x(), ee0.y(), 0.5 * scene.size.z());
  config.sim.block.euler_zyx = Eigen::Vector3d::Zero();
}

void placeOnFace(ContactTaskGeometry& g, const ExperimentWorld& w, double face_x, double scale,
                 const Eigen::Matrix3d& R_rh, const PushParameters& push,
                 const HandParameters& hand) {
  const Eigen::Vector3d ee = w.simWorld().linkPose("ee").translation;
  const Eigen::Vector3d n_r = R_rh * push.direction.normalized();
  const Eigen::Vector3d face =
      w.worldToRobotFrame(Eigen::Vector3d(face_x, ee.y(), ee.z())) - w.worldToRobotFrame(ee);
  g.surface_m = face.dot(n_r) / scale;  // device travel to the face
  const double mean_grip = 0.5 * (hand.grip_min + hand.grip_max);
  g.goal_m = g.surface_m + push.target_force_n / (mean_grip * hand.stiffness_n_per_m);
}

std::vector<SampledTrajectory::Point> contactTaskPoints(ContactTask task,
                                                        const ContactTaskGeometry& g) {
  const Eigen::Vector3d start = Eigen::Vector3d::Zero();
  const Eigen::Vector3d goal = g.goal_m * g.direction;
  std::vector<SampledTrajectory::Point> points = {{0.0, start, true}};
  double t = tGoal(g);
  switch (task) {
    case ContactTask::kSteadyPush:
      points.push_back({t, goal, true});
      if (g.release) {
        points.push_back({t + kHoldAfterGoal, goal, true});
        points.push_back({t + kHoldAfterGoal + kBack, start, true});
      }
      points.push_back({60.0, g.release ? start : goal, true});
      break;
    case ContactTask::kTap: {
      const double depth = g.surface_m + kTapDepth;
      t = kTapStart + depth / (kTapSpeedFactor * g.speed_m_s);
      points.push_back({kTapStart, start, true});
      points.push_back({t, depth * g.direction, true});
      points.push_back({t + kTapBack, start, true});
      points.push_back({60.0, start, true});
      break;
    }
    case ContactTask::kSlide: {
      const Eigen::Vector3d slid = goal + kSlideLength * g.lateral;
      points.push_back({t, goal, true});
      points.push_back({t + kSlidePause, goal, true});
      points.push_back({t + kSlidePause + kSlideS, slid, true});
      points.push_back({t + kSlidePause + kSlideS + kSlideRest, slid, true});
      if (g.release) {
        points.push_back({t + kSlidePause + kSlideS + kSlideRest + kBack, start, true});
      }
      points.push_back({60.0, g.release ? start : slid, true});
      break;
    }
  }
  return points;
}

std::pair<double, double> contactTaskWindow(ContactTask task, const ContactTaskGeometry& g,
                                            double t_contact) {
  switch (task) {
    case ContactTask::kTap:
      return {t_contact, t_contact + 1.0};
    case ContactTask::kSlide: {
      const double begin = std::max(t_contact + 0.1, tGoal(g) + kSlidePause);
      return {begin, tGoal(g) + kSlidePause + kSlideS};
    }
    case ContactTask::kSteadyPush:
      break;
  }
  return {t_contact + 0.1, t_contact + 1.6};
}

}  // namespace tether
