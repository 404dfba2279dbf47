#pragma once
// The robot as Tether drives it, built once from its URDF and profile and shared as const by
// everything that needs it (like Pinocchio's Model): the model in the profile's nominal pose, the
// end-effector, F/T and feet frames, the tool's load on the F/T sensor, a legged robot's parts.
//
//   const RobotSetup robot = loadRobotSetup("deploy/robots/quadruped_manipulator.urdf", "");
//   forwardKinematics(robot.model(), data, q);  data.frame_placement[robot.eeFrame()];

#include <optional>
#include <string>
#include <vector>

#include "common/model/robot_model.hpp"
#include "common/model/robot_profile.hpp"
#include "common/model/tool_load.hpp"

namespace tether {

/// What a floating-base robot stands on.
struct LeggedSetup {
  static constexpr int kMaxFeet = 8;
  // The profile's feet, in the order of the force blocks: each foot's contact frame, at its
  // collision sphere's centre ("<foot>_contact" where the sphere is offset from the foot frame).
  std::vector<int> foot_frames;
  int base_frame = -1;  // the URDF's root link
};

class RobotSetup {
 public:
  /// The robot of a loaded profile. Throws ProfileError naming the file and the link or joint for
  /// a robot Tether cannot drive: buildProfileModel's refusals, then the first of
  /// checkRobotSetup's problems (and how many more): what the bring-up check refuses, the server,
  /// the simulator and the bridge refuse.
  explicit RobotSetup(RobotProfile profile);

  const RobotProfile& profile() const { return profile_; }
  const RobotModel& model() const { return model_; }
  bool floating() const { return legged_.has_value(); }
  int eeFrame() const { return ee_frame_; }
  /// The F/T sensor's frame, -1 without one (no wrench feedback).
  int ftFrame() const { return ft_frame_; }
  /// What the F/T sensor feels with nothing touching the tool (zero without a sensor).
  const ToolLoad& toolLoad() const { return tool_load_; }
  /// The feet and base of a floating-base robot; nullopt for a fixed base.
  const std::optional<LeggedSetup>& legged() const { return legged_; }
  /// The feet's frames in force-block order; empty for a fixed base.
  const std::vector<int>& footFrames() const;
  /// The actuated joints (n_a).
  int numJoints() const { return model_.nv - model_.num_base_dofs; }

 private:
  RobotProfile profile_;
  RobotModel model_;
  int ee_frame_ = -1;
  int ft_frame_ = -1;
  ToolLoad tool_load_;
  std::optional<LeggedSetup> legged_;
};

/// The robot of a URDF and its profile as a user or a config writes them (projectFile); profile
/// empty: defaultProfilePath(urdf), else everything inferred. Throws UrdfError / ProfileError
/// naming the file.
RobotSetup loadRobotSetup(const std::string& urdf, const std::string& profile);

/// What keeps Tether from driving the robot beyond the profile's own problems, one line each
/// naming the joint or link (empty: none): a joint without a velocity limit > 0, a count of feet
/// outside [2, LeggedSetup::kMaxFeet], a self-collision obstacle not fixed to the base.
std::vector<std::string> robotSetupProblems(const RobotProfile& profile, const RobotModel& model);

/// Every problem the bring-up check reports: checkRobotProfile's, then robotSetupProblems' (what
/// the setup refuses is among them).
std::vector<std::string> checkRobotSetup(const RobotProfile& profile, const RobotModel& model,
                                         std::vector<std::string>* notes = nullptr);

}  // namespace tether
