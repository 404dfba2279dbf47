#pragma once
// The F/T sensor from the contact impulses and momenta of the links beyond it (not joint feedback).

#include <string>
#include <vector>

#include <LinearMath/btVector3.h>
#include <Eigen/Core>

#include "common/se3.hpp"
#include "sim_robot/sim_world.hpp"
#include "sim_robot/urdf_description.hpp"

class btMultiBody;

namespace tether {

/// One step's reading: updateMomenta after the physics step, then beginStep, addContact for each
/// contact point, finishStep. The sensor link may be merged into a body with links before it (a
/// flange on a fixed joint): the part beyond the sensor is then a piece of that body with its own
/// mass, CoM and inertia. Allocates nothing after construction.
class FtSensorEmulation {
 public:
  /// The URDF links at and beyond sensor_link; no sensor (a zero wrench at the identity) when
  /// sensor_link is not a link of robot.
  FtSensorEmulation(const RobotDescription& robot, const std::string& sensor_link);

  /// Index into robot.frames of the sensor link, or -1.
  int frame() const { return frame_; }
  /// Per frame of the robot: at or beyond the sensor.
  bool distal(int frame) const { return distal_[frame] != 0; }

  /// Momentum and angular momentum (about each piece's CoM) of the pieces beyond the sensor;
  /// with keep_previous, their rates over the step of dt just taken.
  void updateMomenta(const btMultiBody& body, double dt, bool keep_previous);

  /// Starts the sum of the step's contacts, about the sensor origin.
  void beginStep(const Transform& sensor_pose_world);
  /// A contact force on the robot's URDF link `frame` from `other` (a robot frame, or -1):
  /// counted when it acts across the sensor, i.e. on a link beyond it from something that is not.
  void addContact(int frame, int other, const Eigen::Vector3d& force_world,
                  const Eigen::Vector3d& point_world, bool pushing);
  /// Newton-Euler of the pieces beyond the sensor: what they push on the arm is the contact
  /// wrench plus their weight minus their rate of momentum. Writes state's ft_* fields.
  void finishStep(const Eigen::Vector3d& gravity_world, SimState& state) const;

 private:
  /// The part of one body beyond the sensor, in the body's Bullet (CoM, principal) frame.
  struct Piece {
    int link = -1;  // index into robot.links
    double mass = 0.0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com
  };

  int frame_ = -1;
  std::vector<char> distal_;  // per robot frame
  std::vector<Piece> pieces_;
  std::vector<Eigen::Vector3d> momentum_;  // world, per piece
  std::vector<Eigen::Vector3d> angular_momentum_;
  std::vector<Eigen::Vector3d> momentum_rate_;
  std::vector<Eigen::Vector3d> angular_momentum_rate_;
  std::vector<Eigen::Vector3d> com_;
  std::vector<btVector3> omega_local_, velocity_local_;  // compTreeLinkVelocities scratch

  Transform sensor_pose_world_;
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_ = Eigen::Vector3d::Zero();
  bool in_contact_ = false;
};

}  // namespace tether
