#include "common/model/robot_profile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include <Eigen/Dense>

#include "common/config.hpp"
#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/rotations.hpp"

namespace tether {
namespace {

constexpr double kDefaultSphereRadius = 0.04;  // m: the shipped robot's arm spheres
constexpr double kFootOnGroundTolerance = 0.005;

/// %g of a number: a tiny value reads as its magnitude (-2e-09), never as -0.000000.
std::string num(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "none" : out;
}

// ---- the URDF's tree, by link index ----

class UrdfTree {
 public:
  explicit UrdfTree(const ParsedUrdf& urdf) : urdf_(urdf) {}

  const UrdfLink& link(int i) const { return urdf_.links[i]; }
  int parentLink(int i) const {
    const int j = urdf_.links[i].parent_joint;
    return j < 0 ? -1 : urdf_.joints[j].parent_link;
  }
  bool actuated(int joint) const { return urdf_.joints[joint].kind != UrdfJointKind::kFixed; }

  /// Joints from the root down to link i (root first).
  std::vector<int> jointsTo(int i) const {
    std::vector<int> joints;
    for (int l = i; urdf_.links[l].parent_joint >= 0; l = parentLink(l)) {
      joints.push_back(urdf_.links[l].parent_joint);
    }
    std::reverse(joints.begin(), joints.end());
    return joints;
  }
  std::vector<int> actuatedJointsTo(int i) const {
    std::vector<int> out;
    for (const int j : jointsTo(i)) {
      if (actuated(j)) out.push_back(j);
    }
    return out;
  }
  /// Whether a is link b or one of its ancestors.
  bool isAncestorOrSelf(int a, int b) const {
    for (int l = b; l >= 0; l = parentLink(l)) {
      if (l == a) return true;
    }
    return false;
  }
  /// No actuated joint below link i.
  bool rigidSubtree(int i) const {
    for (const int j : urdf_.links[i].child_joints) {
      if (actuated(j) || !rigidSubtree(urdf_.joints[j].child_link)) return false;
    }
    return true;
  }
  bool hasSphere(int i) const { return sphere(i) != nullptr; }
  /// The link's first collision sphere (its radius in size.x()), or nullptr.
  const UrdfCollision* sphere(int i) const {
    for (const UrdfCollision& c : urdf_.links[i].collisions) {
      if (c.kind == UrdfGeometryKind::kSphere && c.size.x() > 0.0) return &c;
    }
    return nullptr;
  }
  int jointIndex(const std::string& name) const {
    for (int j = 0; j < static_cast<int>(urdf_.joints.size()); ++j) {
      if (urdf_.joints[j].name == name) return j;
    }
    return -1;
  }

 private:
  const ParsedUrdf& urdf_;
};

// ---- reading the profile ----

/// What every key's reader needs: the URDF and its tree, the profile's root map and the file name
/// its messages start with.
struct Reader {
  Reader(const ParsedUrdf& parsed, const ConfigNode& yaml_root, std::string file_name)
      : urdf(parsed),
        tree(parsed),
        root(yaml_root),
        file(std::move(file_name)),
        root_name(parsed.links[parsed.root].name) {}

  const ParsedUrdf& urdf;
  UrdfTree tree;
  const ConfigNode& root;
  std::string file;
  std::string root_name;  // the URDF's root link

  bool has(const std::string& key) const { return root.has(key); }
  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw ProfileError(file + ": " + key + ": " + message);
  }
  int link(const std::string& key, const std::string& name) const {
    const int i = urdf.findLink(name);
    if (i < 0) fail(key, "no link named '" + name + "' in " + urdf.source_path);
    return i;
  }
};

std::optional<Eigen::Vector3d> parseTriple(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  std::istringstream in(*text);
  Eigen::Vector3d v;
  if (!(in >> v(0) >> v(1) >> v(2))) return std::nullopt;  // the model's loader names it
  return v;
}

/// The URDF's <tether:nominal> as a ProfileNominal (positions already checked by the loader).
std::optional<ProfileNominal> urdfNominal(const ParsedUrdf& urdf) {
  if (!urdf.nominal) return std::nullopt;
  ProfileNominal out;
  out.base_position = parseTriple(urdf.nominal->base_position);
  out.base_euler_zyx = parseTriple(urdf.nominal->base_euler_zyx);
  for (const UrdfNominal::Joint& joint : urdf.nominal->joints) {
    if (joint.position) out.joints.emplace_back(joint.name, *joint.position);
  }
  out.source = "URDF " + urdf.source_path + " <tether:nominal>";
  return out;
}

CollisionObstacle obstacleFromPrimitive(const std::string& link, const UrdfCollision& c) {
  CollisionObstacle o;
  o.link = link;
  o.link_to_shape = c.link_to_shape;
  o.kind = c.kind == UrdfGeometryKind::kBox ? CollisionObstacle::Kind::kBox
                                            : CollisionObstacle::Kind::kCylinder;
  o.size = c.size;
  return o;
}

/// The link's box and cylinder collision primitives (meshes and spheres are skipped).
std::vector<CollisionObstacle> urdfObstacles(const ParsedUrdf& urdf, int link) {
  std::vector<CollisionObstacle> out;
  for (const UrdfCollision& c : urdf.links[link].collisions) {
    if (c.kind == UrdfGeometryKind::kBox || c.kind == UrdfGeometryKind::kCylinder) {
      out.push_back(obstacleFromPrimitive(urdf.links[link].name, c));
    }
  }
  return out;
}

std::string describeObstacles(const std::vector<CollisionObstacle>& obstacles) {
  std::string out;
  for (const CollisionObstacle& o : obstacles) {
    out += (out.empty() ? "" : ", ") + o.link + " " +
           (o.kind == CollisionObstacle::Kind::kBox
                ? "box " + num(o.size.x()) + " x " + num(o.size.y()) + " x " + num(o.size.z())
                : "cylinder r " + num(o.size.x()) + " h " + num(o.size.z()));
  }
  return out.empty() ? "none" : out;
}

/// Foot positions in the root link's frame at the nominal pose (for the trot diagonals).
std::vector<Eigen::Vector3d> nominalFeetInBase(const RobotProfile& profile) {
  RobotProfile fixed = profile;
  fixed.base = BaseType::kFixed;  // only the joints matter; no nominal check here
  const RobotModel model = profileModelUnchecked(fixed);
  RobotData data(model);
  forwardKinematics(model, data, model.nominal_configuration);
  updateFramePlacements(model, data);
  std::vector<Eigen::Vector3d> out;
  for (const std::string& foot : profile.feet) {
    out.push_back(data.frame_placement[model.frameIndex(foot)].translation);
  }
  return out;
}

/// The trot pairs of four feet: front-left with hind-right and front-right with hind-left, the
/// pair of feet[0] first; empty when the feet are not one per quadrant.
std::vector<std::vector<int>> diagonalPairs(const std::vector<Eigen::Vector3d>& p) {
  if (p.size() != 4) return {};
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : p) centre += x / 4.0;
  int quadrant[2][2] = {{-1, -1}, {-1, -1}};  // [front][left]
  for (int i = 0; i < 4; ++i) {
    const int front = p[i].x() > centre.x(), left = p[i].y() > centre.y();
    if (quadrant[front][left] >= 0) return {};
    quadrant[front][left] = i;
  }
  std::vector<int> a{quadrant[1][1], quadrant[0][0]}, b{quadrant[1][0], quadrant[0][1]};
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (std::find(a.begin(), a.end(), 0) != a.end()) return {a, b};
  return {b, a};
}

// ---- the profile's keys: a reader each, and an inferrer for what is absent ----
//
// readProfile calls them in this order, which is also the order of RobotProfile::inferred: the
// feet decide an absent base, the base decides whether feet are kept, the feet decide an absent
// end effector, the end effector the arm joints, and the nominal pose the inferred gait groups.

/// The feet as given: links of the URDF, each listed once.
std::vector<int> readFeet(const Reader& r) {
  std::vector<int> foot_links;
  for (const std::string& name : r.root.get<std::vector<std::string>>("feet")) {
    const int l = r.link("feet", name);
    if (std::find(foot_links.begin(), foot_links.end(), l) != foot_links.end()) {
      r.fail("feet", "link '" + name + "' is listed twice");
    }
    foot_links.push_back(l);
  }
  return foot_links;
}

/// The rigid leaves with a sphere, >= 2 actuated joints from the root, at the depth most of them
/// share, in file order (reported once the base is known, by keepFeet).
std::vector<int> inferFeet(const Reader& r) {
  const ParsedUrdf& urdf = r.urdf;
  const UrdfTree& tree = r.tree;
  std::vector<int> foot_links;
  for (int l = 0; l < static_cast<int>(urdf.links.size()); ++l) {
    if (!tree.hasSphere(l) || !tree.rigidSubtree(l) || tree.actuatedJointsTo(l).size() < 2) {
      continue;
    }
    // The deepest such link of a rigid chain (a sphere on the shank and the foot: the foot).
    bool below = false;
    for (int m = 0; m < static_cast<int>(urdf.links.size()); ++m) {
      below = below || (m != l && tree.hasSphere(m) && tree.isAncestorOrSelf(l, m));
    }
    if (!below) foot_links.push_back(l);
  }
  // The legs share one depth: a sphere-tipped tool deeper down an arm is not a foot.
  std::map<std::size_t, int> count;
  for (const int l : foot_links) ++count[tree.actuatedJointsTo(l).size()];
  std::size_t leg_depth = 0;
  int most = 0;
  for (const auto& [depth, n] : count) {
    if (n > most) {
      leg_depth = depth;
      most = n;
    }
  }
  std::erase_if(foot_links, [&](int l) { return tree.actuatedJointsTo(l).size() != leg_depth; });
  return foot_links;
}

/// feet: the given ones, or those inferred.
std::vector<int> readFootLinks(const Reader& r) {
  return r.has("feet") ? readFeet(r) : inferFeet(r);
}

/// base: fixed when no feet were found, else floating.
void inferBase(RobotProfile& p, std::size_t feet_found) {
  p.base = feet_found >= 2 ? BaseType::kFloating : BaseType::kFixed;
  p.inferred.push_back(
      std::string("base: ") + (p.floating() ? "floating" : "fixed") +
      (p.floating() ? " (" + std::to_string(feet_found) + " feet found)"
                    : " (no feet: no rigid leaf link with a sphere collision below 2 joints)"));
}

void readBase(RobotProfile& p, const Reader& r, std::size_t feet_found) {
  if (!r.has("base")) return inferBase(p, feet_found);
  const std::string base = r.root.get<std::string>("base");
  if (base == "fixed") {
    p.base = BaseType::kFixed;
  } else if (base == "floating") {
    p.base = BaseType::kFloating;
  } else {
    r.fail("base", "must be fixed or floating (got '" + base + "')");
  }
}

/// The feet against the base: a floating base stands on at least 2 (p.feet, and the inference
/// reported), a fixed base has none (given ones are refused, inferred ones dropped).
void keepFeet(RobotProfile& p, const Reader& r, std::vector<int>& foot_links) {
  if (!p.floating()) {
    if (r.has("feet")) r.fail("feet", "a fixed base has no feet");
    foot_links.clear();
    return;
  }
  if (foot_links.size() < 2) {
    r.fail("feet", r.has("feet") ? "a floating base needs at least 2 feet (got " +
                                       std::to_string(foot_links.size()) + ")"
                                 : "none found (no rigid leaf link with a sphere collision "
                                   "below 2 joints of " +
                                       r.root_name + "); name them");
  }
  for (const int l : foot_links) p.feet.push_back(r.urdf.links[l].name);
  if (!r.has("feet")) {
    p.inferred.push_back("feet: " + joinNames(p.feet) +
                         " (the rigid leaf links with a sphere collision, " +
                         std::to_string(r.tree.actuatedJointsTo(foot_links[0]).size()) +
                         " joints below " + r.root_name + ", in file order)");
  }
}

/// The first foot whose leg joint (an actuated joint from the root to the foot) the given joint
/// is, or -1: a leg joint is never an arm joint.
int footMovedBy(const Reader& r, const std::vector<int>& foot_links, int joint) {
  for (const int f : foot_links) {
    const std::vector<int> leg = r.tree.actuatedJointsTo(f);
    if (std::find(leg.begin(), leg.end(), joint) != leg.end()) return f;
  }
  return -1;
}

/// end_effector: the deepest leaf that is not a foot and is moved by no leg joint (first in file
/// order): a leaf hanging from a shank beside its foot is part of the leg. A legged robot with no
/// such leaf has no arm: the root link (the body).
int inferEndEffector(RobotProfile& p, const Reader& r, const std::vector<int>& foot_links) {
  int ee = -1;
  std::size_t best_depth = 0;
  for (int l = 0; l < static_cast<int>(r.urdf.links.size()); ++l) {
    if (!r.urdf.links[l].child_joints.empty()) continue;
    bool on_leg = false;
    for (const int f : foot_links) on_leg = on_leg || r.tree.isAncestorOrSelf(l, f);
    for (const int j : r.tree.actuatedJointsTo(l))
      on_leg = on_leg || footMovedBy(r, foot_links, j) >= 0;
    if (on_leg) continue;
    const std::size_t depth = r.tree.actuatedJointsTo(l).size();
    if (depth > best_depth) {
      best_depth = depth;
      ee = l;
    }
  }
  if (ee < 0 && p.floating()) {
    // A body on its legs, no arm: the operator moves the body.
    p.inferred.push_back("end_effector: " + r.root_name +
                         " (no arm: no leaf link below an actuated joint that is not on a leg; "
                         "the operator moves the body)");
    return r.urdf.root;
  }
  if (ee < 0) {
    r.fail("end_effector",
           "cannot be inferred: no leaf link below an actuated joint that is "
           "not a foot; name the frame the operator moves");
  }
  p.inferred.push_back("end_effector: " + r.urdf.links[ee].name +
                       (p.floating() ? " (the deepest leaf link that is not a foot)"
                                     : " (the last link of the chain)"));
  return ee;
}

/// The end effector's link (p.end_effector), which must carry no foot.
int readEndEffector(RobotProfile& p, const Reader& r, const std::vector<int>& foot_links) {
  const int ee = r.has("end_effector")
                     ? r.link("end_effector", r.root.get<std::string>("end_effector"))
                     : inferEndEffector(p, r, foot_links);
  p.end_effector = r.urdf.links[ee].name;
  for (const int f : foot_links) {
    // The body (the root, or a link welded to it) carries every foot and is moved by no leg.
    if (p.floating() && r.tree.isAncestorOrSelf(ee, f) && !r.tree.actuatedJointsTo(ee).empty()) {
      r.fail("end_effector",
             "link '" + p.end_effector + "' carries the foot '" + r.urdf.links[f].name + "'");
    }
  }
  return ee;
}

/// arm_joints: the actuated joints from the base to the end effector.
void inferArmJoints(RobotProfile& p, const Reader& r, const std::vector<int>& ee_joints) {
  for (const int j : ee_joints) p.arm_joints.push_back(r.urdf.joints[j].name);
  p.inferred.push_back("arm_joints: " + joinNames(p.arm_joints) + " (the actuated joints from " +
                       r.root_name + " to " + p.end_effector + ")");
}

/// Each given arm joint must move the end effector and no foot; a fixed base needs at least one.
void readArmJoints(RobotProfile& p, const Reader& r, int ee, const std::vector<int>& foot_links) {
  const std::vector<int> ee_joints = r.tree.actuatedJointsTo(ee);
  for (const int j : ee_joints) {
    const int foot = footMovedBy(r, foot_links, j);
    if (foot < 0) continue;
    r.fail(r.has("arm_joints") ? "arm_joints" : "end_effector",
           "link '" + p.end_effector + "' is moved by '" + r.urdf.joints[j].name +
               "', a joint of the leg of foot '" + r.urdf.links[foot].name +
               "' (a leg joint is never an arm joint; name a link the arm moves)");
  }
  if (r.has("arm_joints")) {
    for (const std::string& name : r.root.get<std::vector<std::string>>("arm_joints")) {
      const int j = r.tree.jointIndex(name);
      if (j < 0) r.fail("arm_joints", "no joint named '" + name + "' in " + r.urdf.source_path);
      if (std::find(ee_joints.begin(), ee_joints.end(), j) == ee_joints.end()) {
        r.fail("arm_joints", "joint '" + name + "' is not an actuated joint between " +
                                 r.root_name + " and the end effector " + p.end_effector);
      }
      p.arm_joints.push_back(name);
    }
  } else {
    inferArmJoints(p, r, ee_joints);
  }
  if (!p.floating() && p.arm_joints.empty()) {
    r.fail("end_effector", "link '" + p.end_effector + "' is moved by no actuated joint");
  }
}

/// ft_sensor: a link, or none; absent: none. Whether it lies on the arm is checked by
/// buildProfileModel and checkRobotProfile.
void readFtSensor(RobotProfile& p, const Reader& r) {
  if (!r.has("ft_sensor")) {
    p.inferred.push_back("ft_sensor: none (no wrench feedback; name the link to have it)");
    return;
  }
  const std::string name = r.root.get<std::string>("ft_sensor");
  if (name != "none") {
    r.link("ft_sensor", name);
    p.ft_sensor = name;
  }
}

/// gait_groups as given: groups of p.feet, each foot in one group at most (inferGaitGroups once
/// the nominal pose is known when absent).
void readGaitGroups(RobotProfile& p, const Reader& r) {
  if (!r.has("gait_groups")) return;
  if (!p.floating()) r.fail("gait_groups", "a fixed base has no feet");
  const auto groups = r.root.get<std::vector<std::vector<std::string>>>("gait_groups");
  std::set<int> seen;
  for (const std::vector<std::string>& names : groups) {
    std::vector<int> group;
    for (const std::string& name : names) {
      const auto it = std::find(p.feet.begin(), p.feet.end(), name);
      if (it == p.feet.end()) r.fail("gait_groups", "'" + name + "' is not one of the feet");
      const int index = static_cast<int>(it - p.feet.begin());
      if (!seen.insert(index).second) {
        r.fail("gait_groups", "foot '" + name + "' is in more than one group");
      }
      group.push_back(index);
    }
    std::sort(group.begin(), group.end());
    if (!group.empty()) p.gait_groups.push_back(group);
  }
}

/// gait_groups of a floating base: the trot diagonals of the nominal pose (four feet, one per
/// quadrant), else none.
void inferGaitGroups(RobotProfile& p) {
  if (!p.floating()) return;
  p.gait_groups = diagonalPairs(nominalFeetInBase(p));
  std::string groups;
  for (const std::vector<int>& g : p.gait_groups) {
    std::vector<std::string> names;
    for (const int i : g) names.push_back(p.feet[i]);
    // Appended piece by piece: GCC 12 sees a false -Wrestrict in "[" + string&& + "]" here.
    groups.append(groups.empty() ? "[" : ", [").append(joinNames(names)).append("]");
  }
  p.inferred.push_back(p.gait_groups.empty()
                           ? "gait_groups: none (standing only; the trot diagonals are inferred "
                             "for four feet, one per quadrant)"
                           : "gait_groups: " + groups + " (the diagonals of the nominal pose)");
}

/// nominal: the profile's over the URDF's <tether:nominal>, per joint; absent: the URDF's.
void readNominal(RobotProfile& p, const Reader& r) {
  const std::optional<ProfileNominal> from_urdf = urdfNominal(r.urdf);
  if (!r.has("nominal")) {
    p.inferred.push_back(from_urdf ? "nominal: the URDF's <tether:nominal>"
                                   : "nominal: none (joints at 0" +
                                         std::string(p.floating() ? ", base at the origin)" : ")"));
    p.nominal = from_urdf;
    return;
  }
  const ConfigNode n = r.root.child("nominal");
  ProfileNominal merged = from_urdf.value_or(ProfileNominal{});
  if (n.has("base_position") || n.has("base_euler_zyx")) {
    if (!p.floating()) r.fail("nominal", "a fixed base has no base pose");
  }
  if (n.has("base_position")) merged.base_position = n.get<Eigen::Vector3d>("base_position");
  if (n.has("base_euler_zyx")) merged.base_euler_zyx = n.get<Eigen::Vector3d>("base_euler_zyx");
  if (n.has("joints")) {
    const ConfigNode joints = n.child("joints");
    for (const std::string& name : joints.keys()) {
      const int j = r.tree.jointIndex(name);
      if (j < 0 || !r.tree.actuated(j)) {
        r.fail("nominal.joints", "no actuated joint named '" + name + "' in " + r.urdf.source_path);
      }
      const double value = joints.get<double>(name);
      auto it = std::find_if(merged.joints.begin(), merged.joints.end(),
                             [&](const auto& entry) { return entry.first == name; });
      if (it != merged.joints.end()) {
        it->second = value;
      } else {
        merged.joints.emplace_back(name, value);
      }
    }
  }
  merged.source = "profile " + r.file + (from_urdf ? " over " + from_urdf->source : "");
  p.nominal = merged;
}

/// friction: > 0; absent: the default (said for a floating base only: a fixed one has no feet).
void readFriction(RobotProfile& p, const Reader& r) {
  if (r.has("friction")) {
    p.friction = r.root.get<double>("friction", positive, "must be > 0");
  } else if (p.floating()) {
    p.inferred.push_back("friction: " + num(p.friction) + " (the default)");
  }
}

/// self_collision.spheres: the end effector, the F/T link and the link two joints above the end
/// effector (each once), of the default radius; none without an arm.
void inferSpheres(RobotProfile& p, const Reader& r) {
  std::vector<std::string> names;
  if (!p.arm_joints.empty()) {
    names.push_back(p.end_effector);
    if (p.ft_sensor) names.push_back(*p.ft_sensor);
    if (p.arm_joints.size() >= 2) {
      const int j = r.tree.jointIndex(p.arm_joints[p.arm_joints.size() - 2]);
      names.push_back(r.urdf.links[r.urdf.joints[j].child_link].name);
    }
  }
  std::vector<std::string> unique;
  for (const std::string& n : names) {
    if (std::find(unique.begin(), unique.end(), n) == unique.end()) unique.push_back(n);
  }
  for (const std::string& n : unique) p.collision_spheres.push_back({n, kDefaultSphereRadius});
  p.inferred.push_back(
      "self_collision.spheres: " + joinNames(unique) +
      (unique.empty() ? " (no arm)"
                      : ", radius " + num(kDefaultSphereRadius) + " (the end effector" +
                            (p.ft_sensor ? ", the F/T link" : "") +
                            (p.arm_joints.size() >= 2 ? ", the link two joints above it)" : ")")));
}

void readSpheres(RobotProfile& p, const Reader& r, const ConfigNode& sc) {
  if (!sc.has("spheres")) return inferSpheres(p, r);
  int i = 0;
  for (const ConfigNode& s : sc.childList("spheres")) {
    const std::string key = "self_collision.spheres[" + std::to_string(i++) + "]";
    CollisionSphere sphere;
    sphere.link = r.urdf.links[r.link(key, s.get<std::string>("link"))].name;
    sphere.radius = s.get<double>("radius", positive, "must be > 0");
    p.collision_spheres.push_back(sphere);
  }
}

/// The root link and every link welded to it by fixed joints (the base's rigid body: a massless
/// root's trunk, a head, a sensor cage), root first, then depth first.
std::vector<int> baseBodyLinks(const ParsedUrdf& urdf) {
  std::vector<int> out{urdf.root};
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (const int j : urdf.links[out[i]].child_joints) {
      if (urdf.joints[j].kind == UrdfJointKind::kFixed) out.push_back(urdf.joints[j].child_link);
    }
  }
  return out;
}

/// self_collision.obstacles: the box and cylinder collisions of the base's rigid body, but the
/// arm's mount (the link its first joint hangs from: its first links touch it by design).
void inferObstacles(RobotProfile& p, const Reader& r) {
  const std::vector<int> body = baseBodyLinks(r.urdf);
  for (const int link : body) {
    bool mount = false;
    for (const std::string& name : p.arm_joints) {
      mount = mount || r.urdf.joints[r.tree.jointIndex(name)].parent_link == link;
    }
    if (mount && link != r.urdf.root) continue;
    for (CollisionObstacle& o : urdfObstacles(r.urdf, link)) {
      p.collision_obstacles.push_back(std::move(o));
    }
  }
  const std::string where =
      body.size() == 1 ? r.root_name : r.root_name + " and the links fixed to it";
  p.inferred.push_back("self_collision.obstacles: " + describeObstacles(p.collision_obstacles) +
                       (p.collision_obstacles.empty()
                            ? " (no box or cylinder collision on " + where + ")"
                            : " (the box and cylinder collisions of " + where + ")"));
}

/// One entry of self_collision.obstacles (key names it): a box, a cylinder, or the link's URDF
/// box and cylinder collisions (from_urdf: true).
void readObstacle(RobotProfile& p, const Reader& r, const ConfigNode& o, const std::string& key) {
  const int l = r.link(key, o.get<std::string>("link"));
  const int shapes = o.has("box") + o.has("cylinder") + o.has("from_urdf");
  if (shapes != 1) r.fail(key, "needs exactly one of box, cylinder, from_urdf");
  if (o.has("from_urdf")) {
    if (!o.get<bool>("from_urdf")) r.fail(key, "from_urdf: false means nothing; drop it");
    const std::vector<CollisionObstacle> found = urdfObstacles(r.urdf, l);
    if (found.empty()) {
      r.fail(key, "link '" + r.urdf.links[l].name +
                      "' has no box or cylinder collision in the URDF (give the shape)");
    }
    p.collision_obstacles.insert(p.collision_obstacles.end(), found.begin(), found.end());
    return;
  }
  CollisionObstacle obstacle;
  obstacle.link = r.urdf.links[l].name;
  obstacle.link_to_shape.translation = o.getOr<Eigen::Vector3d>("xyz", Eigen::Vector3d::Zero());
  obstacle.link_to_shape.rotation =
      eulerZyxToRotation<double>(o.getOr<Eigen::Vector3d>("euler_zyx", Eigen::Vector3d::Zero()));
  if (o.has("box")) {
    obstacle.kind = CollisionObstacle::Kind::kBox;
    obstacle.size = o.get<Eigen::Vector3d>("box");
    if (!(obstacle.size.minCoeff() > 0.0)) r.fail(key + ".box", "edges must be > 0");
  } else {
    const ConfigNode c = o.child("cylinder");
    obstacle.kind = CollisionObstacle::Kind::kCylinder;
    const double radius = c.get<double>("radius", positive, "must be > 0");
    obstacle.size =
        Eigen::Vector3d(radius, radius, c.get<double>("length", positive, "must be > 0"));
  }
  p.collision_obstacles.push_back(obstacle);
}

void readObstacles(RobotProfile& p, const Reader& r, const ConfigNode& sc) {
  if (!sc.has("obstacles")) return inferObstacles(p, r);
  int i = 0;
  for (const ConfigNode& o : sc.childList("obstacles")) {
    readObstacle(p, r, o, "self_collision.obstacles[" + std::to_string(i++) + "]");
  }
}

/// self_collision.exclude: pairs of links; absent: none.
void readExclude(RobotProfile& p, const Reader& r, const ConfigNode& sc) {
  if (!sc.has("exclude")) {
    p.inferred.push_back("self_collision.exclude: none (only adjacent links never collide)");
    return;
  }
  for (const std::vector<std::string>& pair :
       sc.get<std::vector<std::vector<std::string>>>("exclude")) {
    if (pair.size() != 2) r.fail("self_collision.exclude", "each entry is a pair of links");
    r.link("self_collision.exclude", pair[0]);
    r.link("self_collision.exclude", pair[1]);
    p.collision_exclude.emplace_back(pair[0], pair[1]);
  }
}

/// mesh_collision: convex_hull | bounding_box; absent: convex_hull (said when the URDF has a mesh).
void readMeshCollision(RobotProfile& p, const Reader& r) {
  if (r.has("mesh_collision")) {
    const std::string mode = r.root.get<std::string>("mesh_collision");
    if (mode == "convex_hull") {
      p.mesh_collision = MeshCollision::kConvexHull;
    } else if (mode == "bounding_box") {
      p.mesh_collision = MeshCollision::kBoundingBox;
    } else {
      r.fail("mesh_collision", "must be convex_hull or bounding_box (got '" + mode + "')");
    }
    return;
  }
  bool meshes = false;
  for (const UrdfLink& link : r.urdf.links) {
    for (const UrdfCollision& c : link.collisions) {
      meshes = meshes || c.kind == UrdfGeometryKind::kMesh;
    }
  }
  if (meshes) p.inferred.push_back("mesh_collision: convex_hull (the default)");
}

/// Every key of the profile, read or inferred, in the order that the inferences depend on.
void readProfile(RobotProfile& p, const ParsedUrdf& urdf, const ConfigNode& root,
                 const std::string& file) {
  const Reader r(urdf, root, file);
  std::vector<int> foot_links = readFootLinks(r);
  readBase(p, r, foot_links.size());
  keepFeet(p, r, foot_links);
  const int ee = readEndEffector(p, r, foot_links);
  readArmJoints(p, r, ee, foot_links);
  readFtSensor(p, r);
  readGaitGroups(p, r);
  readNominal(p, r);
  if (!r.has("gait_groups")) inferGaitGroups(p);  // from the nominal pose
  readFriction(p, r);
  const ConfigNode self_collision = root.childOr("self_collision");
  readSpheres(p, r, self_collision);
  readObstacles(p, r, self_collision);
  readExclude(p, r, self_collision);
  readMeshCollision(p, r);
}

/// Every actuated joint's nominal value checked against its limits, one line per joint outside:
/// the profile's or the URDF's nominal, or 0 for a joint neither names.
std::vector<std::string> nominalLimitProblems(const RobotProfile& profile,
                                              const RobotModel& model) {
  std::vector<std::string> problems;
  for (std::size_t j = 0; j < model.joint_names.size(); ++j) {
    const std::string& name = model.joint_names[j];
    const JointLimits& limits = model.joint_limits[j];
    const double value = model.nominal_configuration(model.num_base_dofs + static_cast<int>(j));
    if (value >= limits.lower && value <= limits.upper) continue;
    const bool named = profile.nominal &&
                       std::any_of(profile.nominal->joints.begin(), profile.nominal->joints.end(),
                                   [&](const auto& n) { return n.first == name; });
    problems.push_back(
        "joint '" + name + "': nominal " + num(value) + " is outside its limits [" +
        num(limits.lower) + ", " + num(limits.upper) + "] (" +
        (named ? profile.nominal->source : std::string("not in the nominal, so at its default 0")) +
        ")");
  }
  return problems;
}

std::optional<std::string> noNominalProblem(const RobotProfile& profile) {
  if (!profile.floating() || (profile.nominal && profile.nominal->base_position)) {
    return std::nullopt;
  }
  return "nominal: the floating base '" + profile.base_link + "' has no nominal pose (neither " +
         (profile.profile_path.empty() ? "a profile" : "the profile " + profile.profile_path) +
         " nor the URDF's <tether:nominal> gives nominal.base_position): it would start at z = 0, "
         "legs through the ground";
}

std::optional<std::string> ftProblem(const RobotProfile& profile, const RobotModel& model) {
  if (!profile.ft_sensor) return std::nullopt;
  const int ft = model.findFrame(*profile.ft_sensor);
  const int ee = model.findFrame(profile.end_effector);
  if (ft < 0 || ee < 0) return "ft_sensor: no frame '" + *profile.ft_sensor + "'";
  const int ft_body = model.frames[ft].body, ee_body = model.frames[ee].body;
  std::set<int> arm_bodies;
  for (const std::string& joint : profile.arm_joints) {
    const auto it = std::find(model.joint_names.begin(), model.joint_names.end(), joint);
    if (it != model.joint_names.end()) {
      arm_bodies.insert(model.num_base_dofs + static_cast<int>(it - model.joint_names.begin()));
    }
  }
  const std::vector<int>& up = ee_body >= 0 ? model.supports[ee_body] : std::vector<int>{};
  const bool on_path = std::find(up.begin(), up.end(), ft_body) != up.end();
  if (on_path && arm_bodies.count(ft_body) != 0) return std::nullopt;
  return "ft_sensor: link '" + *profile.ft_sensor + "' is not on the arm (between " +
         profile.base_link + " and the end effector " + profile.end_effector +
         "): the operator would feel the tool's weight as a constant force";
}

}  // namespace

std::string defaultProfilePath(const std::string& urdf_path) {
  namespace fs = std::filesystem;
  const fs::path urdf(urdf_path);
  const fs::path candidate = urdf.parent_path() / (urdf.stem().string() + ".profile.yaml");
  std::error_code ec;
  return fs::exists(candidate, ec) ? candidate.string() : std::string();
}

RobotProfile loadRobotProfile(const std::string& urdf_path, const std::string& profile_path) {
  if (profile_path.empty()) return robotProfileFromString(urdf_path, "", "");
  std::ifstream in(profile_path);
  if (!in) throw ProfileError(profile_path + ": cannot open the robot profile");
  std::stringstream text;
  text << in.rdbuf();
  return robotProfileFromString(urdf_path, text.str(), profile_path);
}

RobotProfile robotProfileFromString(const std::string& urdf_path, const std::string& yaml_text,
                                    const std::string& source_name) {
  const ParsedUrdf urdf = parseUrdf(urdf_path);
  RobotProfile p;
  p.urdf_path = urdf_path;
  p.profile_path = source_name;
  p.robot_name = urdf.name;
  p.base_link = urdf.links[urdf.root].name;
  try {
    const ConfigFile file =
        ConfigFile::fromString(yaml_text, source_name.empty() ? "(no profile)" : source_name);
    readProfile(p, urdf, file.root(), source_name.empty() ? "(no profile)" : source_name);
    file.finish();
  } catch (const ConfigError& e) {
    throw ProfileError(e.what());
  }
  return p;
}

RobotModel profileModelUnchecked(const RobotProfile& profile) {
  RobotModel model = RobotModel::fromUrdf(profile.urdf_path, profile.base);
  if (!profile.nominal) return model;
  Eigen::VectorXd& q = model.nominal_configuration;
  if (profile.floating()) {
    if (profile.nominal->base_position) q.head<3>() = *profile.nominal->base_position;
    if (profile.nominal->base_euler_zyx) q.segment<3>(3) = *profile.nominal->base_euler_zyx;
  }
  for (const auto& [name, value] : profile.nominal->joints) {
    const auto it = std::find(model.joint_names.begin(), model.joint_names.end(), name);
    if (it == model.joint_names.end()) {
      throw ProfileError(profile.nominal->source + ": nominal.joints: no actuated joint named '" +
                         name + "'");
    }
    q(model.num_base_dofs + static_cast<int>(it - model.joint_names.begin())) = value;
  }
  return model;
}

RobotModel buildProfileModel(const RobotProfile& profile) {
  RobotModel model = profileModelUnchecked(profile);
  const std::string where = profile.profile_path.empty() ? profile.urdf_path : profile.profile_path;
  if (const auto problem = noNominalProblem(profile)) throw ProfileError(where + ": " + *problem);
  const std::vector<std::string> limits = nominalLimitProblems(profile, model);
  if (!limits.empty()) throw ProfileError(where + ": " + limits.front());
  if (const auto problem = ftProblem(profile, model)) throw ProfileError(where + ": " + *problem);
  return model;
}

double supportPolygonMargin(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& p) {
  // Convex hull (Andrew's monotone chain), counter-clockwise.
  std::vector<Eigen::Vector2d> pts = points;
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull;
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t start = hull.size();
    for (const Eigen::Vector2d& q : pts) {
      while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), q) <= 0) {
        hull.pop_back();
      }
      hull.push_back(q);
    }
    hull.pop_back();
    std::reverse(pts.begin(), pts.end());
  }
  if (hull.size() < 2) return -std::numeric_limits<double>::infinity();
  double inside = std::numeric_limits<double>::infinity();   // min distance to the edges
  double outside = std::numeric_limits<double>::infinity();  // distance to the boundary
  bool is_inside = hull.size() >= 3;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d e = b - a;
    const double side = cross(a, b, p) / e.norm();  // > 0: left of the edge (inside)
    if (side <= 0.0) is_inside = false;
    inside = std::min(inside, side);
    const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    outside = std::min(outside, (a + t * e - p).norm());
  }
  return is_inside ? inside : -outside;
}

NominalSummary summarizeNominal(const RobotProfile& profile, const RobotModel& model) {
  NominalSummary s;
  RobotData data(model);
  s.mass = model.totalMass();
  s.com = centerOfMass(model, data, model.nominal_configuration);
  updateFramePlacements(model, data);
  s.ee_position = data.frame_placement[model.frameIndex(profile.end_effector)].translation;
  const Eigen::VectorXd g = computeGeneralizedGravity(model, data, model.nominal_configuration);
  s.holding_torque = g.tail(model.nq - model.num_base_dofs);
  if (!profile.floating()) return s;
  const ParsedUrdf urdf = parseUrdf(profile.urdf_path);
  const UrdfTree tree(urdf);
  std::vector<Eigen::Vector2d> support;
  for (const std::string& foot : profile.feet) {
    const Transform& placement = data.frame_placement[model.frameIndex(foot)];
    const Eigen::Vector3d& p = placement.translation;
    s.foot_positions.push_back(p);
    // The lowest point of the foot's sphere, wherever its <origin> puts it in the foot's frame
    // (the frame itself without one).
    const UrdfCollision* sphere = tree.sphere(urdf.findLink(foot));
    s.foot_lowest_z.push_back(
        sphere == nullptr
            ? p.z()
            : placement.transformPoint(sphere->link_to_shape.translation).z() - sphere->size.x());
    support.push_back(p.head<2>());
  }
  s.support_margin = supportPolygonMargin(support, s.com.head<2>());
  // Vertical foot forces: sum f = m |g|, sum (p - c)_y f = sum (p - c)_x f = 0 (least norm).
  const int n = profile.numFeet();
  Eigen::MatrixXd M(3, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d r = s.foot_positions[i] - s.com;
    M.col(i) << 1.0, r.y(), r.x();
  }
  const Eigen::Vector3d b(-s.mass * model.gravity_world.z(), 0.0, 0.0);
  const Eigen::VectorXd f_z = M.completeOrthogonalDecomposition().solve(b);
  s.foot_force_z.assign(f_z.data(), f_z.data() + n);
  computeFrameJacobians(model, data, model.nominal_configuration);
  Eigen::VectorXd tau = g;
  for (int i = 0; i < n; ++i) {
    tau -= data.frame_jacobian[model.frameIndex(profile.feet[i])].row(2).transpose() * f_z(i);
  }
  s.holding_torque = tau.tail(model.nq - model.num_base_dofs);
  return s;
}

/// What is unphysical about an inertia (mass > 0, positive definite, the triangle inequality), to a
/// tolerance relative to its largest principal moment; nullopt when nothing is. principal: its
/// principal moments, ascending.
std::optional<std::string> inertiaDefect(double mass, const Eigen::Matrix3d& inertia,
                                         double relative_tolerance, Eigen::Vector3d& principal) {
  principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  const double tolerance = relative_tolerance * std::abs(principal(2));
  if (!(mass > 0.0)) return "mass " + num(mass) + " kg is negative";
  if (!(principal(0) > -tolerance) || !(principal(2) > 0.0)) {
    return "mass " + num(mass) + " kg with an inertia that is not positive definite (principal " +
           "moments " + num(principal(0)) + ", " + num(principal(1)) + ", " + num(principal(2)) +
           " kg m^2)";
  }
  if (principal(0) + principal(1) < principal(2) * (1.0 - 1e-9) - tolerance) {
    return "principal moments violate the triangle inequality (" + num(principal(0)) + " + " +
           num(principal(1)) + " < " + num(principal(2)) + " kg m^2)";
  }
  return std::nullopt;
}

/// The links that carry mass, as written. A link on a fixed joint is merged into its parent's
/// body (as the model and the simulator do): one that is unphysical as written (a placeholder of
/// 1e-6 kg whose moments are rounding noise) is judged with the body it joins, to a tolerance
/// relative to that body's inertia, and a note says so.
void addInertiaProblems(const RobotProfile& profile, const RobotModel& model,
                        std::vector<std::string>& problems, std::vector<std::string>* notes) {
  const ParsedUrdf urdf = parseUrdf(profile.urdf_path);
  for (const UrdfLink& link : urdf.links) {
    if (!link.inertial || link.inertial->mass == 0.0) continue;
    Eigen::Vector3d as_written;
    const std::optional<std::string> defect =
        inertiaDefect(link.inertial->mass, link.inertial->inertia, 0.0, as_written);
    if (!defect) continue;
    const bool on_fixed_joint =
        link.parent_joint >= 0 && urdf.joints[link.parent_joint].kind == UrdfJointKind::kFixed;
    const int frame = model.findFrame(link.name);
    const int body = frame < 0 ? -1 : model.frames[frame].body;
    if (!on_fixed_joint || body < 0 || !(link.inertial->mass > 0.0)) {
      problems.push_back("link '" + link.name + "': " + *defect);
      continue;
    }
    // The body's own link: the first frame on it (frames are depth first).
    std::string body_link;
    for (const Frame& f : model.frames) {
      if (f.body == body) {
        body_link = f.name;
        break;
      }
    }
    const BodyInertia& merged = model.inertia[body];
    Eigen::Vector3d principal;
    if (const auto body_defect = inertiaDefect(merged.mass, merged.inertia_com, 1e-9, principal)) {
      problems.push_back("link '" + link.name + "': " + *defect +
                         "; merged on its fixed joint into '" + body_link + "', the body has " +
                         *body_defect);
      continue;
    }
    if (notes != nullptr) {
      notes->push_back("link '" + link.name + "' (" + *defect + ") sits on the fixed joint '" +
                       urdf.joints[link.parent_joint].name + "': judged merged into '" + body_link +
                       "', whose body is physical (mass " + num(merged.mass) +
                       " kg, principal moments " + num(principal(0)) + ", " + num(principal(1)) +
                       ", " + num(principal(2)) + " kg m^2)");
    }
  }
}

std::vector<std::string> checkRobotProfile(const RobotProfile& profile, const RobotModel& model,
                                           std::vector<std::string>* notes) {
  std::vector<std::string> problems;
  if (const auto problem = noNominalProblem(profile)) problems.push_back(*problem);
  for (const std::string& line : nominalLimitProblems(profile, model)) problems.push_back(line);
  if (const auto problem = ftProblem(profile, model)) problems.push_back(*problem);

  addInertiaProblems(profile, model, problems, notes);

  // The end effector moved through arm joints (a floating base alone moves the body frame).
  if (profile.arm_joints.empty() && !profile.floating()) {
    problems.push_back("end_effector: link '" + profile.end_effector +
                       "' is moved by no actuated joint");
  }

  if (profile.floating() && profile.nominal && profile.nominal->base_position) {
    const NominalSummary s = summarizeNominal(profile, model);
    for (int i = 0; i < profile.numFeet(); ++i) {
      const double z = s.foot_lowest_z[i];
      if (std::abs(z) > kFootOnGroundTolerance) {
        problems.push_back("foot '" + profile.feet[i] + "': its lowest point is at z = " + num(z) +
                           " m in the nominal pose, not on the ground (z = 0, within " +
                           num(kFootOnGroundTolerance) + " m)");
      }
    }
    if (!(s.support_margin > 0.0)) {
      problems.push_back("CoM (" + num(s.com.x()) + ", " + num(s.com.y()) +
                         ") is outside the feet's support polygon by " + num(-s.support_margin) +
                         " m in the nominal pose (feet " + joinNames(profile.feet) + ")");
    }
  }
  // Holding the nominal pose within the effort limits (a limit of 0: not given, not checked).
  if (!profile.floating() || (profile.nominal && profile.nominal->base_position)) {
    const NominalSummary s = summarizeNominal(profile, model);
    for (std::size_t j = 0; j < model.joint_names.size(); ++j) {
      const double effort = model.joint_limits[j].effort;
      if (effort > 0.0 && std::abs(s.holding_torque(j)) > effort) {
        problems.push_back("joint '" + model.joint_names[j] + "': holding the nominal pose takes " +
                           num(s.holding_torque(j)) + " N m, beyond its effort limit " +
                           num(effort) + " N m");
      }
    }
  }
  return problems;
}

}  // namespace tether
