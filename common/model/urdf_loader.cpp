// RobotModel::fromUrdf: the parsed URDF as a tree of one-DoF bodies, fixed joints merged into
// their parent body, <tether:nominal>.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "common/model/parsed_urdf.hpp"
#include "common/model/robot_model.hpp"

namespace tether {
namespace {

/// Mass properties accumulated about the body origin: mass, first moment, inertia about origin.
struct InertiaAccumulator {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();

  void add(double m, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia_com) {
    mass += m;
    first_moment += m * com;
    inertia_origin +=
        inertia_com + m * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
  }

  BodyInertia toBodyInertia() const {
    BodyInertia body;
    body.mass = mass;
    if (mass > 0.0) {
      body.com = first_moment / mass;
      body.inertia_com =
          inertia_origin - mass * (body.com.squaredNorm() * Eigen::Matrix3d::Identity() -
                                   body.com * body.com.transpose());
    }
    return body;
  }
};

class TreeBuilder {
 public:
  TreeBuilder(const ParsedUrdf& urdf, RobotModel& model) : urdf_(urdf), model_(model) {}

  int addBody(int parent, const Transform& placement, const Eigen::Vector3d& axis, JointType type) {
    model_.parent.push_back(parent);
    model_.joint_placement.push_back(placement);
    model_.axis.push_back(axis);
    model_.joint_type.push_back(type);
    accumulators_.emplace_back();
    return static_cast<int>(model_.parent.size()) - 1;
  }

  /// Children in document order.
  void visit(const UrdfLink& link, int body, const Transform& body_to_link) {
    model_.frames.push_back(Frame{link.name, body, body_to_link});
    addLinkInertia(link, body, body_to_link);
    std::vector<int> children = link.child_joints;
    std::sort(children.begin(), children.end());
    for (const int j : children) {
      const UrdfJoint& joint = urdf_.joints[j];
      const UrdfLink& child = urdf_.links[joint.child_link];
      const Transform body_to_joint = body_to_link * joint.parent_to_joint;
      if (joint.kind == UrdfJointKind::kFixed) {
        visit(child, body, body_to_joint);
        continue;
      }
      visit(child, addActuatedJoint(joint, body, body_to_joint), Transform::identity());
    }
  }

  void finish() {
    for (const InertiaAccumulator& accumulator : accumulators_) {
      model_.inertia.push_back(accumulator.toBodyInertia());
    }
  }

 private:
  int addActuatedJoint(const UrdfJoint& joint, int parent, const Transform& placement) {
    const std::string where = urdf_.source_path + ": joint '" + joint.name + "': ";
    Eigen::Vector3d axis = joint.axis;
    if (!(axis.norm() > 1e-9)) throw UrdfError(where + "<axis> is zero");
    axis.normalize();
    const JointType type =
        joint.kind == UrdfJointKind::kPrismatic ? JointType::kPrismatic : JointType::kRevolute;
    JointLimits limits;
    if (joint.limits.has_limits) {
      limits.lower = joint.limits.lower;
      limits.upper = joint.limits.upper;
      limits.velocity = joint.limits.velocity;
      limits.effort = joint.limits.effort;
    }
    if (joint.kind == UrdfJointKind::kContinuous) {
      limits.lower = -std::numeric_limits<double>::infinity();
      limits.upper = std::numeric_limits<double>::infinity();
    }
    if (!(limits.lower <= limits.upper)) {
      std::ostringstream message;
      message << where << "<limit> lower (" << limits.lower << ") is above upper (" << limits.upper
              << ")";
      throw UrdfError(message.str());
    }
    if (limits.velocity < 0.0 || limits.effort < 0.0) {
      throw UrdfError(where + "<limit> velocity and effort must be >= 0");
    }
    model_.joint_names.push_back(joint.name);
    model_.joint_limits.push_back(limits);
    return addBody(parent, placement, axis, type);
  }

  void addLinkInertia(const UrdfLink& link, int body, const Transform& body_to_link) {
    if (!link.inertial) return;
    const UrdfInertial& in = *link.inertial;
    const std::string where = urdf_.source_path + ": link '" + link.name + "': ";
    if (!(in.mass >= 0.0)) throw UrdfError(where + "<mass> is negative");
    const Eigen::Matrix3d& inertia_inertial = in.inertia;
    const double min_eigenvalue =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia_inertial).eigenvalues().minCoeff();
    if (min_eigenvalue < -1e-12) {
      std::ostringstream message;  // %g-like: a tiny negative moment reads as itself
      message << where << "<inertia> is not positive semi-definite (smallest principal moment "
              << min_eigenvalue << " kg m^2)";
      throw UrdfError(message.str());
    }
    if (body < 0) return;  // welded to the world: does not move, does not count
    const Transform body_to_inertial = body_to_link * in.link_to_inertial;
    const Eigen::Matrix3d& R = body_to_inertial.rotation;
    accumulators_[body].add(in.mass, body_to_inertial.translation,
                            R * inertia_inertial * R.transpose());
  }

  const ParsedUrdf& urdf_;
  RobotModel& model_;
  std::vector<InertiaAccumulator> accumulators_;
};

Eigen::Vector3d parseVector3(const std::string& where, const char* attribute_name,
                             const std::optional<std::string>& text) {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  if (!text) return value;
  std::istringstream in(*text);
  std::string extra;
  if (!(in >> value(0) >> value(1) >> value(2)) || (in >> extra) || !value.allFinite()) {
    throw UrdfError(where + attribute_name + " must be three numbers (got '" + *text + "')");
  }
  return value;
}

Eigen::VectorXd parseNominal(const ParsedUrdf& urdf, const RobotModel& model) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  if (!urdf.nominal) return q;
  const UrdfNominal& nominal = *urdf.nominal;
  const std::string where = urdf.source_path + ": <tether:nominal>: ";
  if (model.base_type == BaseType::kFloating) {
    q.head<3>() = parseVector3(where, "base_position", nominal.base_position);
    q.segment<3>(3) = parseVector3(where, "base_euler_zyx", nominal.base_euler_zyx);
  }
  for (const UrdfNominal::Joint& joint : nominal.joints) {
    const std::string& name = joint.name;
    const auto it = std::find(model.joint_names.begin(), model.joint_names.end(), name);
    if (it == model.joint_names.end()) {
      throw UrdfError(where + "no actuated joint named '" + name + "'");
    }
    const int index = static_cast<int>(it - model.joint_names.begin());
    if (!joint.position || !std::isfinite(*joint.position)) {
      throw UrdfError(where + "joint '" + name + "': position must be a number");
    }
    const double position = *joint.position;
    const JointLimits& limits = model.joint_limits[index];
    if (position < limits.lower || position > limits.upper) {
      std::ostringstream message;
      message << where << "joint '" << name << "': position " << position
              << " is outside its limits [" << limits.lower << ", " << limits.upper << "]";
      throw UrdfError(message.str());
    }
    q(model.num_base_dofs + index) = position;
  }
  return q;
}

void addFloatingBase(TreeBuilder& builder) {
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY(),
                        ez = Eigen::Vector3d::UnitZ();
  const Transform identity = Transform::identity();
  int body = -1;
  for (const Eigen::Vector3d& axis : {ex, ey, ez}) {
    body = builder.addBody(body, identity, axis, JointType::kPrismatic);
  }
  for (const Eigen::Vector3d& axis : {ez, ey, ex}) {
    body = builder.addBody(body, identity, axis, JointType::kRevolute);
  }
}

}  // namespace

RobotModel RobotModel::fromUrdf(const std::string& urdf_path, BaseType base_type) {
  const ParsedUrdf urdf = parseUrdf(urdf_path);
  RobotModel model;
  model.name = urdf.name;
  model.source_path = urdf_path;
  model.base_type = base_type;
  TreeBuilder builder(urdf, model);
  int root_body = -1;
  if (base_type == BaseType::kFloating) {
    addFloatingBase(builder);
    root_body = 5;
    model.num_base_dofs = 6;
  }
  builder.visit(urdf.links[urdf.root], root_body, Transform::identity());
  builder.finish();

  model.nq = model.nv = model.numBodies();
  model.supports.resize(model.numBodies());
  for (int i = 0; i < model.numBodies(); ++i) {
    for (int j = i; j >= 0; j = model.parent[j]) model.supports[i].push_back(j);
    std::reverse(model.supports[i].begin(), model.supports[i].end());
  }
  model.nominal_configuration = parseNominal(urdf, model);
  return model;
}

int RobotModel::findFrame(const std::string& frame_name) const {
  for (int i = 0; i < numFrames(); ++i) {
    if (frames[i].name == frame_name) return i;
  }
  return -1;
}

int RobotModel::frameIndex(const std::string& frame_name) const {
  const int index = findFrame(frame_name);
  if (index < 0) throw std::out_of_range(name + ": no frame named '" + frame_name + "'");
  return index;
}

double RobotModel::totalMass() const {
  double mass = 0.0;
  for (const BodyInertia& body : inertia) mass += body.mass;
  return mass;
}

}  // namespace tether
