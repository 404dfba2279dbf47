// RobotModel::fromUrdf: validation with exact messages (tinyxml, which urdfdom itself uses), the
// kinematic tree from urdfdom, fixed joints merged into their parent body, <tether:nominal>.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "common/model/robot_model.hpp"

namespace tether {
namespace {

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw UrdfError(path + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UrdfError(path + ": cannot open the file for reading");
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

const char* attribute(const TiXmlElement* element, const char* attribute_name) {
  const char* value = element->Attribute(attribute_name);
  return value != nullptr ? value : "";
}

/// Checks what urdfdom would reject with a message that names neither file nor element, and
/// returns the document order of the joints (urdfdom keeps them sorted by name).
std::map<std::string, int> validateXml(const std::string& path, const TiXmlElement* robot) {
  std::set<std::string> links;
  for (const TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const std::string name = attribute(link, "name");
    if (name.empty()) {
      throw UrdfError(path + ": line " + std::to_string(link->Row()) +
                      ": <link> has no name attribute");
    }
    if (!links.insert(name).second) throw UrdfError(path + ": link '" + name + "': defined twice");
  }
  std::map<std::string, int> joint_order;
  int index = 0;
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const std::string name = attribute(joint, "name");
    if (name.empty()) {
      throw UrdfError(path + ": line " + std::to_string(joint->Row()) +
                      ": <joint> has no name attribute");
    }
    const std::string where = path + ": joint '" + name + "': ";
    const std::string type = attribute(joint, "type");
    if (type.empty()) throw UrdfError(where + "no type attribute");
    if (type == "floating" || type == "planar") {
      throw UrdfError(where + "joint type '" + type +
                      "' is not supported (use revolute, continuous, prismatic or fixed)");
    }
    if (type != "revolute" && type != "continuous" && type != "prismatic" && type != "fixed") {
      throw UrdfError(where + "unknown joint type '" + type + "'");
    }
    for (const char* end : {"parent", "child"}) {
      const TiXmlElement* element = joint->FirstChildElement(end);
      if (element == nullptr) throw UrdfError(where + "no <" + end + ">");
      const std::string link = attribute(element, "link");
      if (links.count(link) == 0) {
        throw UrdfError(where + "<" + end + "> link '" + link + "' is not defined");
      }
    }
    const TiXmlElement* limit = joint->FirstChildElement("limit");
    if ((type == "revolute" || type == "prismatic") && limit == nullptr) {
      throw UrdfError(where + type + " joint has no <limit>");
    }
    if (limit != nullptr && type != "fixed") {
      for (const char* required : {"effort", "velocity"}) {
        if (limit->Attribute(required) == nullptr) {
          throw UrdfError(where + "<limit> has no " + required + " attribute");
        }
      }
    }
    if (!joint_order.emplace(name, index++).second) {
      throw UrdfError(where + "defined twice");
    }
  }
  return joint_order;
}

Transform toTransform(const urdf::Pose& pose) {
  Transform t;
  t.translation = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  t.rotation =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .normalized()
          .toRotationMatrix();
  return t;
}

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
  TreeBuilder(const std::string& path, const urdf::ModelInterface& urdf_model,
              const std::map<std::string, int>& joint_order, RobotModel& model)
      : path_(path), urdf_model_(urdf_model), joint_order_(joint_order), model_(model) {}

  int addBody(int parent, const Transform& placement, const Eigen::Vector3d& axis, JointType type) {
    model_.parent.push_back(parent);
    model_.joint_placement.push_back(placement);
    model_.axis.push_back(axis);
    model_.joint_type.push_back(type);
    accumulators_.emplace_back();
    return static_cast<int>(model_.parent.size()) - 1;
  }

  void visit(const urdf::Link& link, int body, const Transform& body_to_link) {
    model_.frames.push_back(Frame{link.name, body, body_to_link});
    addLinkInertia(link, body, body_to_link);
    std::vector<urdf::JointSharedPtr> children = link.child_joints;
    std::sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return joint_order_.at(a->name) < joint_order_.at(b->name);
    });
    for (const urdf::JointSharedPtr& joint : children) {
      const urdf::LinkConstSharedPtr child = urdf_model_.getLink(joint->child_link_name);
      const Transform body_to_joint =
          body_to_link * toTransform(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        visit(*child, body, body_to_joint);
        continue;
      }
      visit(*child, addActuatedJoint(*joint, body, body_to_joint), Transform::identity());
    }
  }

  void finish() {
    for (const InertiaAccumulator& accumulator : accumulators_) {
      model_.inertia.push_back(accumulator.toBodyInertia());
    }
  }

 private:
  int addActuatedJoint(const urdf::Joint& joint, int parent, const Transform& placement) {
    const std::string where = path_ + ": joint '" + joint.name + "': ";
    Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!(axis.norm() > 1e-9)) throw UrdfError(where + "<axis> is zero");
    axis.normalize();
    const JointType type =
        joint.type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
    JointLimits limits;
    if (joint.limits) {
      limits.lower = joint.limits->lower;
      limits.upper = joint.limits->upper;
      limits.velocity = joint.limits->velocity;
      limits.effort = joint.limits->effort;
    }
    if (joint.type == urdf::Joint::CONTINUOUS) {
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

  void addLinkInertia(const urdf::Link& link, int body, const Transform& body_to_link) {
    if (!link.inertial) return;
    const urdf::Inertial& in = *link.inertial;
    const std::string where = path_ + ": link '" + link.name + "': ";
    if (!(in.mass >= 0.0)) throw UrdfError(where + "<mass> is negative");
    Eigen::Matrix3d inertia_inertial;
    inertia_inertial << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const double min_eigenvalue =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia_inertial).eigenvalues().minCoeff();
    if (min_eigenvalue < -1e-12) throw UrdfError(where + "<inertia> is not positive semi-definite");
    if (body < 0) return;  // welded to the world: does not move, does not count
    const Transform body_to_inertial = body_to_link * toTransform(in.origin);
    const Eigen::Matrix3d& R = body_to_inertial.rotation;
    accumulators_[body].add(in.mass, body_to_inertial.translation,
                            R * inertia_inertial * R.transpose());
  }

  const std::string& path_;
  const urdf::ModelInterface& urdf_model_;
  const std::map<std::string, int>& joint_order_;
  RobotModel& model_;
  std::vector<InertiaAccumulator> accumulators_;
};

Eigen::Vector3d parseVector3(const std::string& where, const char* attribute_name,
                             const TiXmlElement* element) {
  const char* text = element->Attribute(attribute_name);
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  if (text == nullptr) return value;
  std::istringstream in(text);
  std::string extra;
  if (!(in >> value(0) >> value(1) >> value(2)) || (in >> extra) || !value.allFinite()) {
    throw UrdfError(where + attribute_name + " must be three numbers (got '" + text + "')");
  }
  return value;
}

Eigen::VectorXd parseNominal(const std::string& path, const TiXmlElement* robot,
                             const RobotModel& model) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq);
  const TiXmlElement* nominal = robot->FirstChildElement("tether:nominal");
  if (nominal == nullptr) return q;
  const std::string where = path + ": <tether:nominal>: ";
  if (model.base_type == BaseType::kFloating) {
    q.head<3>() = parseVector3(where, "base_position", nominal);
    q.segment<3>(3) = parseVector3(where, "base_euler_zyx", nominal);
  }
  for (const TiXmlElement* joint = nominal->FirstChildElement("tether:joint"); joint != nullptr;
       joint = joint->NextSiblingElement("tether:joint")) {
    const std::string name = attribute(joint, "name");
    const auto it = std::find(model.joint_names.begin(), model.joint_names.end(), name);
    if (it == model.joint_names.end()) {
      throw UrdfError(where + "no actuated joint named '" + name + "'");
    }
    const int index = static_cast<int>(it - model.joint_names.begin());
    double position = 0.0;
    if (joint->QueryDoubleAttribute("position", &position) != TIXML_SUCCESS ||
        !std::isfinite(position)) {
      throw UrdfError(where + "joint '" + name + "': position must be a number");
    }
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
  const std::string xml = readFile(urdf_path);
  TiXmlDocument document;
  document.Parse(xml.c_str());
  if (document.Error()) {
    throw UrdfError(urdf_path + ": malformed XML at line " + std::to_string(document.ErrorRow()) +
                    ", column " + std::to_string(document.ErrorCol()) + ": " +
                    document.ErrorDesc());
  }
  const TiXmlElement* robot = document.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    throw UrdfError(urdf_path + ": the root element is not <robot>");
  }
  const std::map<std::string, int> joint_order = validateXml(urdf_path, robot);

  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(xml);
  if (!urdf_model) {
    throw UrdfError(urdf_path + ": urdfdom rejected the description (its message is above)");
  }

  RobotModel model;
  model.name = urdf_model->getName();
  model.source_path = urdf_path;
  model.base_type = base_type;
  TreeBuilder builder(urdf_path, *urdf_model, joint_order, model);
  int root_body = -1;
  if (base_type == BaseType::kFloating) {
    addFloatingBase(builder);
    root_body = 5;
    model.num_base_dofs = 6;
  }
  builder.visit(*urdf_model->getRoot(), root_body, Transform::identity());
  builder.finish();

  model.nq = model.nv = model.numBodies();
  model.supports.resize(model.numBodies());
  for (int i = 0; i < model.numBodies(); ++i) {
    for (int j = i; j >= 0; j = model.parent[j]) model.supports[i].push_back(j);
    std::reverse(model.supports[i].begin(), model.supports[i].end());
  }
  model.nominal_configuration = parseNominal(urdf_path, robot, model);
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
