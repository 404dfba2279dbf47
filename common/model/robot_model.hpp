#pragma once
// The immutable rigid-body model of a robot, loaded from URDF: a tree of one-DoF bodies
// (fixed joints merged into their parent), inertias, joint axes and limits, and named frames.

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/model/parsed_urdf.hpp"
#include "common/se3.hpp"

namespace tether {

/// A fixed base is welded to the world at the URDF root; a floating base adds the paper's six
/// coordinates q_b = (r_IB, yaw, pitch, roll) in front of the joints, with v_b = dq_b/dt.
enum class BaseType { kFixed, kFloating };

enum class JointType { kRevolute, kPrismatic };

/// Mass properties of one body, in the body's (joint) frame.
struct BodyInertia {
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // about the CoM, body axes
};

/// A named frame rigidly attached to a body (body == -1: the world, for a fixed base's root).
struct Frame {
  std::string name;
  int body = -1;
  Transform placement;  // T_body_frame
};

/// Limits of an actuated joint (URDF <limit>); a continuous joint has infinite position limits.
struct JointLimits {
  double lower = 0.0;
  double upper = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
};

/// Bodies are numbered so that parent[i] < i; body i moves with coordinate q(i) and velocity
/// v(i) (nq == nv == number of bodies). A floating base is six virtual bodies 0..5 (prismatic
/// along world x, y, z, then revolute about z, y, x), which gives exactly the coordinates
/// (r_IB, yaw, pitch, roll) and velocities d/dt of them; body 5 carries the URDF root link.
/// Build it once with fromUrdf and share it as const; per-thread work goes into RobotData.
struct RobotModel {
  static RobotModel fromUrdf(const std::string& urdf_path, BaseType base_type);

  std::string name;
  std::string source_path;
  BaseType base_type = BaseType::kFixed;
  int nq = 0;
  int nv = 0;
  int num_base_dofs = 0;  // 6 for a floating base, else 0

  std::vector<int> parent;                 // per body, -1 for a root
  std::vector<Transform> joint_placement;  // T_parent_joint (joint at q = 0)
  std::vector<Eigen::Vector3d> axis;       // unit joint axis in the body frame
  std::vector<JointType> joint_type;
  std::vector<BodyInertia> inertia;
  std::vector<std::vector<int>> supports;  // per body: itself and its ancestors, increasing

  std::vector<Frame> frames;              // every URDF link, depth first in file order
  std::vector<std::string> joint_names;   // actuated joints, in q order after the base
  std::vector<JointLimits> joint_limits;  // per actuated joint
  Eigen::VectorXd nominal_configuration;  // <tether:nominal>, joints default to 0
  Eigen::Vector3d gravity_world = Eigen::Vector3d(0.0, 0.0, -9.81);

  int numBodies() const { return static_cast<int>(parent.size()); }
  int numFrames() const { return static_cast<int>(frames.size()); }
  /// Index of the named frame, or -1.
  int findFrame(const std::string& frame_name) const;
  /// Index of the named frame; throws std::out_of_range naming it if absent.
  int frameIndex(const std::string& frame_name) const;
  /// Sum of the masses of the moving bodies (a fixed base's root link does not move).
  double totalMass() const;
};

}  // namespace tether
