#include "sim_robot/urdf_description.hpp"

#include <cmath>
#include <fstream>
#include <limits>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace tether {

namespace {

Transform toTransform(const urdf::Pose& pose) {
  Transform t;
  const Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  t.rotation = q.normalized().toRotationMatrix();
  t.translation = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

std::string where(const std::string& path, const std::string& element) {
  return "sim_robot: " + path + ": " + element + ": ";
}

/// Inertial frame on the principal axes: I = V diag(lambda) V^T with V a proper rotation.
void setInertia(const std::string& path, const urdf::Link& link, bool massless_ok, SimLink& out) {
  if (!link.inertial) {
    if (massless_ok) {
      out.mass = 0.0;
      out.com_to_link = Transform::identity();
      return;
    }
    throw SimUrdfError(where(path, "link " + link.name) +
                       "has no <inertial>; every moving link needs a mass and an inertia");
  }
  const urdf::Inertial& inertial = *link.inertial;
  if (!(inertial.mass > 0.0) && !massless_ok) {
    throw SimUrdfError(where(path, "link " + link.name) + "mass must be > 0 (got " +
                       std::to_string(inertial.mass) + ")");
  }
  Eigen::Matrix3d inertia;
  inertia << inertial.ixx, inertial.ixy, inertial.ixz,  //
      inertial.ixy, inertial.iyy, inertial.iyz,         //
      inertial.ixz, inertial.iyz, inertial.izz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(inertia);
  Eigen::Matrix3d axes = eigen.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  const Eigen::Vector3d principal = eigen.eigenvalues();
  if (inertial.mass > 0.0 && !(principal.minCoeff() > 0.0)) {
    throw SimUrdfError(where(path, "link " + link.name) +
                       "inertia must be positive definite (smallest principal moment " +
                       std::to_string(principal.minCoeff()) + " kg m^2)");
  }
  Transform link_to_com = toTransform(inertial.origin);
  link_to_com.rotation = link_to_com.rotation * axes;
  out.mass = inertial.mass;
  out.principal_inertia = principal;
  out.com_to_link = link_to_com.inverse();
}

void addShapes(const std::string& path, const urdf::Link& link, SimLink& out) {
  for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    SimShape shape;
    shape.link_to_shape = toTransform(collision->origin);
    const urdf::Geometry& geometry = *collision->geometry;
    switch (geometry.type) {
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(geometry);
        shape.kind = SimShapeKind::kBox;
        shape.size = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
        shape.kind = SimShapeKind::kCylinder;
        shape.size = Eigen::Vector3d(cylinder.radius, cylinder.radius, cylinder.length);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(geometry);
        shape.kind = SimShapeKind::kSphere;
        shape.size = Eigen::Vector3d::Constant(sphere.radius);
        break;
      }
      default:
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

/// Appends the links below `link` (which is robot.links[link_index]) depth first.
void addSubtree(const std::string& path, const urdf::Link& link, int link_index,
                RobotDescription& robot) {
  for (const urdf::JointSharedPtr& joint : link.child_joints) {
    const urdf::LinkConstSharedPtr child_link = [&] {
      for (const urdf::LinkSharedPtr& candidate : link.child_links) {
        if (candidate->name == joint->child_link_name) return urdf::LinkConstSharedPtr(candidate);
      }
      return urdf::LinkConstSharedPtr();
    }();
    if (!child_link) {
      throw SimUrdfError(where(path, "joint " + joint->name) + "child link " +
                         joint->child_link_name + " not found");
    }
    SimLink child;
    child.name = child_link->name;
    child.parent = link_index;
    child.joint_name = joint->name;
    child.parent_to_joint = toTransform(joint->parent_to_joint_origin_transform);
    const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
    SimJoint actuated;
    actuated.name = joint->name;
    switch (joint->type) {
      case urdf::Joint::FIXED:
        child.joint = SimJointKind::kFixed;
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        child.joint = SimJointKind::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        child.joint = SimJointKind::kPrismatic;
        break;
      default:
        throw SimUrdfError(where(path, "joint " + joint->name) +
                           "only fixed, revolute, continuous and prismatic joints are simulated");
    }
    if (child.joint != SimJointKind::kFixed) {
      if (!(axis.norm() > 1e-9)) {
        throw SimUrdfError(where(path, "joint " + joint->name) + "<axis> must be non-zero");
      }
      child.axis_link = axis.normalized();
      actuated.kind = child.joint;
      if (!joint->limits) {
        throw SimUrdfError(where(path, "joint " + joint->name) +
                           "needs a <limit> with effort and velocity for torque control");
      }
      const double inf = std::numeric_limits<double>::infinity();
      const bool continuous = joint->type == urdf::Joint::CONTINUOUS;
      actuated.lower = continuous ? -inf : joint->limits->lower;
      actuated.upper = continuous ? inf : joint->limits->upper;
      actuated.velocity = joint->limits->velocity;
      actuated.effort = joint->limits->effort;
      if (!(actuated.effort > 0.0)) {
        throw SimUrdfError(where(path, "joint " + joint->name + " <limit>") +
                           "effort must be > 0 (got " + std::to_string(actuated.effort) + ")");
      }
      if (!continuous && !(actuated.lower < actuated.upper)) {
        throw SimUrdfError(where(path, "joint " + joint->name + " <limit>") +
                           "lower must be < upper");
      }
    }
    setInertia(path, *child_link, false, child);
    addShapes(path, *child_link, child);
    robot.links.push_back(child);
    if (child.joint != SimJointKind::kFixed) {
      actuated.link = static_cast<int>(robot.links.size()) - 1;
      robot.joints.push_back(actuated);
    }
    addSubtree(path, *child_link, static_cast<int>(robot.links.size()) - 1, robot);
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
  if (!std::ifstream(urdf_path)) {
    throw SimUrdfError("sim_robot: " + urdf_path + ": cannot open the robot description");
  }
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) {
    throw SimUrdfError("sim_robot: " + urdf_path +
                       ": urdfdom could not parse the robot description (see its message above)");
  }
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw SimUrdfError("sim_robot: " + urdf_path + ": no root link");
  RobotDescription robot;
  robot.name = model->getName();
  robot.source_path = urdf_path;
  SimLink base;
  base.name = root->name;
  setInertia(urdf_path, *root, fixed_base, base);
  addShapes(urdf_path, *root, base);
  robot.links.push_back(base);
  addSubtree(urdf_path, *root, 0, robot);
  if (robot.joints.empty()) {
    throw SimUrdfError("sim_robot: " + urdf_path + ": no actuated joint to simulate");
  }
  return robot;
}

}  // namespace tether
