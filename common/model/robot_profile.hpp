#pragma once
// A robot profile: what Tether needs to teleoperate a robot and cannot read from its URDF, in one
// short YAML file next to the URDF (no edits to the URDF). Every key is optional; what is absent is
// inferred from the URDF, and every inference is recorded in RobotProfile::inferred so that tools
// print what was assumed. Keys (names are URDF link and joint names):
//
//   base: fixed | floating              # inferred: floating when feet are found, else fixed
//   end_effector: ee                    # the frame x_d drives, moved by no leg joint; inferred:
//                                       # the deepest leaf link of the arm chain (a fixed base:
//                                       # the chain's last link; a legged robot with no arm: the
//                                       # root link, the body)
//   ft_sensor: ft_sensor | none         # the link the F/T sensor measures; must lie on the arm
//                                       # (between the base and the end effector); inferred: none
//   feet: [LF_FOOT, RF_FOOT, ...]       # floating base, >= 2 contact frames, in the order of the
//                                       # force blocks; inferred: the leaf links (through fixed
//                                       # joints) with a sphere collision, >= 2 joints from the
//                                       # root, at the depth most of them share (a sphere-tipped
//                                       # arm is deeper), in file order
//   gait_groups: [[LF_FOOT, RH_FOOT], [RF_FOOT, LH_FOOT]]   # feet that swing together (trot);
//                                       # inferred for four feet: the diagonals of the nominal pose
//   arm_joints: [arm_joint1, ...]       # inferred: the actuated joints from the base to the
//                                       # end effector
//   nominal:                            # standing / home configuration; overrides the URDF's
//     base_position: [0, 0, 0.52]       # <tether:nominal>; a floating base must have one of them
//     base_euler_zyx: [0, 0, 0]         # yaw pitch roll, rad
//     joints: {LF_HFE: 0.6, ...}        # absent joints: the URDF's nominal, else 0
//   friction: 0.7                       # foot-ground Coulomb coefficient the controller assumes
//   self_collision:
//     spheres: [{link: ee, radius: 0.04}, ...]   # arm bodies kept away from the obstacles;
//                                                # inferred: the end effector, the F/T link and the
//                                                # arm link two joints above the end effector
//     obstacles:                        # body-fixed shapes; inferred: the collision
//       - {link: base, box: [0.6, 0.3, 0.15], xyz: [0, 0, 0]}        # primitives (boxes and
//       - {link: lidar_cage, cylinder: {radius: 0.08, length: 0.12}} # cylinders along z) of the
//                                       # base link and the links fixed to it, not the arm's mount
//       - {link: base, from_urdf: true}   # that link's URDF box and cylinder collisions
//                                         # (any shape: also euler_zyx; an empty list: none)
//     exclude: [[LF_THIGH, base], ...]  # link pairs the simulator never collides (an SRDF's
//                                       # disable_collisions), besides adjacent links
//   mesh_collision: convex_hull | bounding_box   # how the simulator uses mesh collision geometry
//
// The two shipped robots are deploy/robots/<name>.profile.yaml.

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/model/parsed_urdf.hpp"
#include "common/model/robot_model.hpp"
#include "common/se3.hpp"

namespace tether {

/// Thrown for a profile that cannot be read or does not fit its URDF; the message names the file,
/// the key and the link or joint.
class ProfileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A sphere around a frame of the arm (centre at the frame's origin).
struct CollisionSphere {
  std::string link;
  double radius = 0.0;
};

/// A body-fixed obstacle the spheres keep clear of: a box (edges) or a cylinder along its z
/// (size = (radius, radius, length)), placed in the frame of link.
struct CollisionObstacle {
  enum class Kind { kBox, kCylinder };
  Kind kind = Kind::kBox;
  std::string link;
  Transform link_to_shape;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
};

enum class MeshCollision { kConvexHull, kBoundingBox };

/// The nominal configuration as given (by the profile or the URDF), before it meets the model.
struct ProfileNominal {
  std::optional<Eigen::Vector3d> base_position;
  std::optional<Eigen::Vector3d> base_euler_zyx;  // yaw, pitch, roll
  std::vector<std::pair<std::string, double>> joints;
  std::string source;  // "profile <file>" or "URDF <file> <tether:nominal>"
};

struct RobotProfile {
  std::string urdf_path;     // as resolved (absolute or project-relative)
  std::string profile_path;  // empty: no profile file, everything inferred
  std::string robot_name;    // the URDF's <robot name>
  BaseType base = BaseType::kFixed;
  std::string base_link;  // the URDF root link
  std::string end_effector;
  std::optional<std::string> ft_sensor;       // nullopt: no F/T sensor (no wrench feedback)
  std::vector<std::string> feet;              // floating base only, in force-block order
  std::vector<std::vector<int>> gait_groups;  // indices into feet; empty: standing only
  std::vector<std::string> arm_joints;        // from the base towards the end effector
  std::optional<ProfileNominal> nominal;      // nullopt: none anywhere (refused for floating)
  double friction = 0.7;
  std::vector<CollisionSphere> collision_spheres;
  std::vector<CollisionObstacle> collision_obstacles;
  std::vector<std::pair<std::string, std::string>> collision_exclude;
  MeshCollision mesh_collision = MeshCollision::kConvexHull;

  /// One line per key that was inferred, e.g. "end_effector: ee (the last link of the chain)".
  std::vector<std::string> inferred;

  bool floating() const { return base == BaseType::kFloating; }
  int numFeet() const { return static_cast<int>(feet.size()); }
};

/// The profile path Tether uses when none is given: <dir>/<stem>.profile.yaml next to the URDF
/// when that file exists, else empty.
std::string defaultProfilePath(const std::string& urdf_path);

/// Parses the URDF and the profile (profile_path empty: everything inferred), infers what is
/// absent and checks every name against the URDF. Throws UrdfError for the URDF, ProfileError for
/// the profile (naming file, key and the link or joint).
RobotProfile loadRobotProfile(const std::string& urdf_path, const std::string& profile_path);
/// The same from YAML text (source_name stands for the file in messages).
RobotProfile robotProfileFromString(const std::string& urdf_path, const std::string& yaml_text,
                                    const std::string& source_name);

/// The model with the profile's nominal applied as given (nothing checked but the joint names):
/// what checkRobotProfile looks at.
RobotModel profileModelUnchecked(const RobotProfile& profile);

/// The rigid-body model of the profile's robot with its nominal configuration applied. Throws
/// ProfileError for a floating base without a nominal pose, or a nominal joint outside its limits
/// (naming the joint, the value and the limits).
RobotModel buildProfileModel(const RobotProfile& profile);

/// Every problem the bring-up check finds, one line each naming the link or joint (empty: none):
/// the nominal within the joint limits; a floating base's feet on the ground (|z_foot - z_min| of
/// the lowest point below 5 mm) and its CoM over the support polygon; the F/T link on the arm;
/// inertias (mass > 0 and positive definite for links that carry mass, with their real
/// magnitudes; a link on a fixed joint that is not, judged with the body it is merged into); the
/// end effector reachable through arm joints. notes: what was done where the URDF is odd but
/// usable, one line each.
std::vector<std::string> checkRobotProfile(const RobotProfile& profile, const RobotModel& model,
                                           std::vector<std::string>* notes = nullptr);

/// The nominal pose's figures the bring-up check prints (foot data: floating base only).
struct NominalSummary {
  double mass = 0.0;                              // kg, the moving bodies
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  // world
  Eigen::Vector3d ee_position = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> foot_positions;  // per foot, world
  std::vector<double> foot_lowest_z;            // the foot frame's z less its sphere's radius
  double support_margin = 0.0;  // m: CoM to the support polygon's edge (xy), < 0 outside
  /// Joint torques that hold the nominal pose at rest (per actuated joint): g(q), less for a
  /// floating base the feet's vertical forces (least-norm, balancing weight and tilt about the
  /// CoM).
  Eigen::VectorXd holding_torque;
  std::vector<double> foot_force_z;  // N per foot, those forces
};
NominalSummary summarizeNominal(const RobotProfile& profile, const RobotModel& model);

/// Signed distance of p to the boundary of the convex hull of points (> 0 inside); -infinity for
/// fewer than 2 distinct points. Two points: the hull is a segment, p is never inside.
double supportPolygonMargin(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& p);

}  // namespace tether
