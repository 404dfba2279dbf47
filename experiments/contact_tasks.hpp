#pragma once
// The hand's intended motion for each contact task (experiments.hpp ContactTask), in the device
// frame F_h, and the task's scored window once the first contact is known.

#include <utility>
#include <vector>

#include <Eigen/Core>

#include "experiments/experiments.hpp"
#include "operator_station/human/human_operator.hpp"
#include "operator_station/human/intended_trajectory.hpp"
#include "protocol/random.hpp"

namespace tether {

struct ContactTaskGeometry {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // F_h, unit: toward the face
  Eigen::Vector3d lateral = Eigen::Vector3d::UnitY();    // F_h, unit: along the face
  double surface_m = 0.0;                                // device travel to the face
  double goal_m = 0.0;     // device travel to the goal of a push (past the face)
  double speed_m_s = 0.1;  // device approach speed
  bool release = true;     // back to the start after the task (the drift's return)
};

/// The surface and goal of g as the hand sees them from w's settled end effector: the block's face
/// (at x = face_x in F_w) along the push direction mapped to F_r by R_rh, in device travel at the
/// coupling's scale, and past it the goal at which the hand's spring pushes with the push's
/// target force.
void placeOnFace(ContactTaskGeometry& g, const ExperimentWorld& w, double face_x, double scale,
                 const Eigen::Matrix3d& R_rh, const PushParameters& push,
                 const HandParameters& hand);

/// The contact trials' seeded push and hand, drawn from rng in this order after the gap: the
/// approach speed (options' when set, else the config's push) and the target force, each by
/// +-20 %, and the hand (a person's arm with the seed's grip under options.human_arm, else the
/// config's) stiffer or softer by up to 10 %.
struct SeededPush {
  PushParameters push;
  HandParameters hand;
};
SeededPush seededPush(const ExperimentOptions& options, const WorldConfig& config, Random& rng,
                      std::uint64_t seed);
/// The contact scene's block in config's world, upright, its face at x = face_x (F_w), centred
/// on the settled end effector's y and standing on the ground.
void placeBlock(WorldConfig& config, const ContactScene& scene, double face_x);

/// The waypoints of the hand's intended position (t, F_h), ending at 60 s.
std::vector<SampledTrajectory::Point> contactTaskPoints(ContactTask task,
                                                        const ContactTaskGeometry& g);
/// The scored window [begin, end] (s, trial time) of a task whose first contact came at
/// t_contact, for the same geometry.
std::pair<double, double> contactTaskWindow(ContactTask task, const ContactTaskGeometry& g,
                                            double t_contact);

}  // namespace tether
