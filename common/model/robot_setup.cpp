#include "common/model/robot_setup.hpp"

#include <utility>

#include "common/deploy_files.hpp"

namespace tether {

namespace {

/// The file a problem of the setup is reported against (as buildProfileModel does).
const std::string& sourceOf(const RobotProfile& profile) {
  return profile.profile_path.empty() ? profile.urdf_path : profile.profile_path;
}

int bodyOf(const RobotModel& model, int frame) {
  return model.frames[static_cast<std::size_t>(frame)].body;
}

void addVelocityLimitProblems(const RobotModel& model, std::vector<std::string>& problems) {
  for (std::size_t j = 0; j < model.joint_limits.size(); ++j) {
    if (!(model.joint_limits[j].velocity > 0.0)) {
      problems.push_back("joint '" + model.joint_names[j] + "' needs a velocity limit > 0");
    }
  }
}

void addLeggedProblems(const RobotProfile& profile, const RobotModel& model,
                       std::vector<std::string>& problems) {
  if (!profile.floating()) return;
  const int feet = profile.numFeet();
  if (feet < 2 || feet > LeggedSetup::kMaxFeet) {
    problems.push_back("feet: a legged robot needs 2 to " + std::to_string(LeggedSetup::kMaxFeet) +
                       " feet, not " + std::to_string(feet));
  }
  // The self-collision terms hold the obstacles in the base's frame.
  if (profile.collision_spheres.empty() || profile.collision_obstacles.empty()) return;
  const int base_body = bodyOf(model, model.frameIndex(profile.base_link));
  for (const CollisionObstacle& o : profile.collision_obstacles) {
    if (bodyOf(model, model.frameIndex(o.link)) != base_body) {
      problems.push_back("self_collision obstacle on '" + o.link +
                         "': the link must be fixed to the base '" + profile.base_link +
                         "' (no joint between them moves)");
    }
  }
}

/// The frame a foot stands on: where its collision sphere's <origin> puts the centre, added to the
/// model as "<foot>_contact" (the foot frame's orientation) when the origin moves it off the foot
/// frame; the foot frame itself otherwise. The ground pushes through the sphere, so a contact
/// placed at a frame the sphere is offset from would act with the wrong lever arm.
int contactFrame(RobotModel& model, const ParsedUrdf& urdf, const std::string& foot) {
  const int frame = model.frameIndex(foot);
  const int link = urdf.findLink(foot);
  if (link < 0) return frame;
  for (const UrdfCollision& c : urdf.links[static_cast<std::size_t>(link)].collisions) {
    if (c.kind != UrdfGeometryKind::kSphere) continue;
    if (c.link_to_shape.translation.isZero(0.0)) return frame;
    Transform offset;
    offset.translation = c.link_to_shape.translation;
    const Frame& f = model.frames[static_cast<std::size_t>(frame)];
    model.frames.push_back(Frame{foot + "_contact", f.body, f.placement * offset});
    return model.numFrames() - 1;
  }
  return frame;
}

}  // namespace

std::vector<std::string> robotSetupProblems(const RobotProfile& profile, const RobotModel& model) {
  std::vector<std::string> problems;
  addVelocityLimitProblems(model, problems);
  addLeggedProblems(profile, model, problems);
  return problems;
}

std::vector<std::string> checkRobotSetup(const RobotProfile& profile, const RobotModel& model,
                                         std::vector<std::string>* notes) {
  std::vector<std::string> problems = checkRobotProfile(profile, model, notes);
  for (std::string& line : robotSetupProblems(profile, model)) problems.push_back(std::move(line));
  return problems;
}

RobotSetup::RobotSetup(RobotProfile profile)
    : profile_(std::move(profile)), model_(buildProfileModel(profile_)) {
  // What the bring-up check refuses, the setup refuses: one list, one code path.
  const std::vector<std::string> problems = checkRobotSetup(profile_, model_);
  if (!problems.empty()) {
    std::string more;
    if (problems.size() > 1) {
      more = " (and " + std::to_string(problems.size() - 1) +
             " more problems: tether_robot_check --urdf " + profile_.urdf_path + " lists them)";
    }
    throw ProfileError(sourceOf(profile_) + ": " + problems.front() + more);
  }
  ee_frame_ = model_.frameIndex(profile_.end_effector);
  if (profile_.ft_sensor) ft_frame_ = model_.frameIndex(*profile_.ft_sensor);
  const ParsedUrdf urdf = parseUrdf(profile_.urdf_path);
  if (profile_.ft_sensor) tool_load_ = toolLoadOf(urdf, *profile_.ft_sensor);
  if (!profile_.floating()) return;
  LeggedSetup legged;
  for (const std::string& foot : profile_.feet) {
    legged.foot_frames.push_back(contactFrame(model_, urdf, foot));
  }
  legged.base_frame = model_.frameIndex(profile_.base_link);
  legged_ = std::move(legged);
}

const std::vector<int>& RobotSetup::footFrames() const {
  static const std::vector<int> kNoFeet;
  return legged_ ? legged_->foot_frames : kNoFeet;
}

RobotSetup loadRobotSetup(const std::string& urdf, const std::string& profile) {
  const std::string urdf_path = projectFile(urdf);
  return RobotSetup(loadRobotProfile(
      urdf_path, profile.empty() ? defaultProfilePath(urdf_path) : projectFile(profile)));
}

}  // namespace tether
