#pragma once
// What the simulator needs from a parsed URDF (common/model/parsed_urdf.hpp), in Bullet's terms:
// every link as a multibody link whose frame is its centre of mass on the principal axes of
// inertia, the joints between them, the collision primitives, the actuated joints' limits.

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/se3.hpp"

namespace tether {

/// Thrown for a URDF the simulator cannot use; the message names the file and the element.
class SimUrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class SimShapeKind { kBox, kCylinder, kSphere };

/// A collision primitive: box edges, cylinder (radius, radius, length along its z), sphere
/// (radius, radius, radius).
struct SimShape {
  SimShapeKind kind = SimShapeKind::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Transform link_to_shape;  // T_link_shape, in the URDF link frame
};

enum class SimJointKind { kFixed, kRevolute, kPrismatic };

/// One URDF link as a multibody link. The base is links[0] (Bullet index -1); links[k] is Bullet
/// link k - 1, and parents come before children.
struct SimLink {
  std::string name;
  int parent = -1;  // index into links, -1 for the base
  SimJointKind joint = SimJointKind::kFixed;
  std::string joint_name;
  Transform parent_to_joint;  // URDF joint origin, T_parentlink_link at q = 0
  Eigen::Vector3d axis_link = Eigen::Vector3d::UnitZ();
  double mass = 0.0;
  Eigen::Vector3d principal_inertia = Eigen::Vector3d::Zero();  // about the CoM, principal axes
  Transform com_to_link;  // T_com_link: the URDF link frame in the Bullet (CoM) frame
  std::vector<SimShape> shapes;
};

/// An actuated joint, in the order the simulator reports them.
struct SimJoint {
  std::string name;
  int link = -1;  // index into links of the link it moves
  SimJointKind kind = SimJointKind::kRevolute;
  double lower = 0.0;  // -inf/+inf for a continuous joint
  double upper = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
};

struct RobotDescription {
  std::string name;
  std::string source_path;
  std::vector<SimLink> links;
  std::vector<SimJoint> joints;

  /// Index into links of the named link, or -1.
  int findLink(const std::string& link_name) const;
  double totalMass() const;
  /// Bullet's link index of links[i]: -1 for the base.
  static int bulletIndex(int link) { return link - 1; }
};

/// Parses the URDF; a fixed base keeps the root link welded to the world (its mass then does not
/// matter and may be zero). Throws SimUrdfError.
RobotDescription describeUrdf(const std::string& urdf_path, bool fixed_base);

}  // namespace tether
