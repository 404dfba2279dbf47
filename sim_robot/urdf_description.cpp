#include "sim_robot/urdf_description.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "common/model/parsed_urdf.hpp"

namespace tether {

namespace {

std::string where(const std::string& path, const std::string& element) {
  return "sim_robot: " + path + ": " + element + ": ";
}

/// Inertial frame on the principal axes: I = V diag(lambda) V^T with V a proper rotation.
void setInertia(const std::string& path, const UrdfLink& link, bool massless_ok, SimLink& out) {
  if (!link.inertial) {
    if (massless_ok) {
      out.mass = 0.0;
      out.com_to_link = Transform::identity();
      return;
    }
    throw SimUrdfError(where(path, "link " + link.name) +
                       "has no <inertial>; every moving link needs a mass and an inertia");
  }
  const UrdfInertial& inertial = *link.inertial;
  if (!(inertial.mass > 0.0) && !massless_ok) {
    throw SimUrdfError(where(path, "link " + link.name) + "mass must be > 0 (got " +
                       std::to_string(inertial.mass) + ")");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertial.inertia);
  Eigen::Matrix3d axes = eigen.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  const Eigen::Vector3d principal = eigen.eigenvalues();
  if (inertial.mass > 0.0 && !(principal.minCoeff() > 0.0)) {
    throw SimUrdfError(where(path, "link " + link.name) +
                       "inertia must be positive definite (smallest principal moment " +
                       std::to_string(principal.minCoeff()) + " kg m^2)");
  }
  Transform link_to_com = inertial.link_to_inertial;
  link_to_com.rotation = link_to_com.rotation * axes;
  out.mass = inertial.mass;
  out.principal_inertia = principal;
  out.com_to_link = link_to_com.inverse();
}

void addShapes(const std::string& path, const UrdfLink& link, SimLink& out) {
  for (const UrdfCollision& collision : link.collisions) {
    SimShape shape;
    shape.link_to_shape = collision.link_to_shape;
    shape.size = collision.size;
    switch (collision.kind) {
      case UrdfGeometryKind::kBox:
        shape.kind = SimShapeKind::kBox;
        break;
      case UrdfGeometryKind::kCylinder:
        shape.kind = SimShapeKind::kCylinder;
        break;
      case UrdfGeometryKind::kSphere:
        shape.kind = SimShapeKind::kSphere;
        break;
      case UrdfGeometryKind::kMesh:
        throw SimUrdfError(where(path, "link " + link.name + " <collision>") +
                           "only box, cylinder and sphere geometry is simulated (meshes are not)");
    }
    if (!(shape.size.array() > 0.0).all()) {
      throw SimUrdfError(where(path, "link " + link.name + " <collision>") +
                         "primitive dimensions must be > 0");
    }
    out.shapes.push_back(shape);
  }
}

SimJointKind simJointKind(UrdfJointKind kind) {
  switch (kind) {
    case UrdfJointKind::kFixed:
      return SimJointKind::kFixed;
    case UrdfJointKind::kRevolute:
    case UrdfJointKind::kContinuous:
      return SimJointKind::kRevolute;
    case UrdfJointKind::kPrismatic:
      return SimJointKind::kPrismatic;
  }
  return SimJointKind::kFixed;
}

/// The actuated joint moving a child link: limits for torque control, axis non-zero.
SimJoint actuatedJoint(const std::string& path, const UrdfJoint& joint, SimLink& child) {
  SimJoint actuated;
  actuated.name = joint.name;
  if (!(joint.axis.norm() > 1e-9)) {
    throw SimUrdfError(where(path, "joint " + joint.name) + "<axis> must be non-zero");
  }
  child.axis_link = joint.axis.normalized();
  actuated.kind = child.joint;
  if (!joint.limits.has_limits) {
    throw SimUrdfError(where(path, "joint " + joint.name) +
                       "needs a <limit> with effort and velocity for torque control");
  }
  const double inf = std::numeric_limits<double>::infinity();
  const bool continuous = joint.kind == UrdfJointKind::kContinuous;
  actuated.lower = continuous ? -inf : joint.limits.lower;
  actuated.upper = continuous ? inf : joint.limits.upper;
  actuated.velocity = joint.limits.velocity;
  actuated.effort = joint.limits.effort;
  if (!(actuated.effort > 0.0)) {
    throw SimUrdfError(where(path, "joint " + joint.name + " <limit>") +
                       "effort must be > 0 (got " + std::to_string(actuated.effort) + ")");
  }
  if (!continuous && !(actuated.lower < actuated.upper)) {
    throw SimUrdfError(where(path, "joint " + joint.name + " <limit>") + "lower must be < upper");
  }
  return actuated;
}

/// Appends the links below `link` (which is robot.links[link_index]) depth first, children in
/// urdfdom's order (by joint name).
void addSubtree(const ParsedUrdf& urdf, const UrdfLink& link, int link_index,
                RobotDescription& robot) {
  const std::string& path = urdf.source_path;
  for (const int j : link.child_joints) {
    const UrdfJoint& joint = urdf.joints[j];
    const UrdfLink& child_link = urdf.links[joint.child_link];
    SimLink child;
    child.name = child_link.name;
    child.parent = link_index;
    child.joint_name = joint.name;
    child.parent_to_joint = joint.parent_to_joint;
    child.joint = simJointKind(joint.kind);
    SimJoint actuated;
    if (child.joint != SimJointKind::kFixed) actuated = actuatedJoint(path, joint, child);
    setInertia(path, child_link, false, child);
    addShapes(path, child_link, child);
    robot.links.push_back(child);
    if (child.joint != SimJointKind::kFixed) {
      actuated.link = static_cast<int>(robot.links.size()) - 1;
      robot.joints.push_back(actuated);
    }
    addSubtree(urdf, child_link, static_cast<int>(robot.links.size()) - 1, robot);
  }
}

}  // namespace

int RobotDescription::findLink(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

double RobotDescription::totalMass() const {
  double mass = 0.0;
  for (const SimLink& link : links) mass += link.mass;
  return mass;
}

RobotDescription describeUrdf(const std::string& urdf_path, bool fixed_base) {
  const ParsedUrdf urdf = [&] {
    try {
      return parseUrdf(urdf_path);
    } catch (const UrdfError& e) {
      throw SimUrdfError(std::string("sim_robot: ") + e.what());
    }
  }();
  const UrdfLink& root = urdf.links[urdf.root];
  RobotDescription robot;
  robot.name = urdf.name;
  robot.source_path = urdf_path;
  SimLink base;
  base.name = root.name;
  setInertia(urdf_path, root, fixed_base, base);
  addShapes(urdf_path, root, base);
  robot.links.push_back(base);
  addSubtree(urdf, root, 0, robot);
  if (robot.joints.empty()) {
    throw SimUrdfError("sim_robot: " + urdf_path + ": no actuated joint to simulate");
  }
  return robot;
}

}  // namespace tether
