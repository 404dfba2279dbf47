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
/// contact point, finishStep. Allocates nothing after construction.
class FtSensorEmulation {
 public:
  /// The links at and beyond sensor_link; no sensor (a zero wrench at the identity) when
  /// sensor_link is not a link of robot.
  FtSensorEmulation(const RobotDescription& robot, const std::string& sensor_link);

  /// Index into robot.links of the sensor link, or -1.
  int link() const { return link_; }

  /// Momentum and angular momentum (about each CoM) of the links beyond the sensor; with
  /// keep_previous, their rates over the step of dt just taken.
  void updateMomenta(const btMultiBody& body, double dt, bool keep_previous);

  /// Starts the sum of the step's contacts, about the sensor origin.
  void beginStep(const Transform& sensor_pose_world);
  /// A contact force on robot link `link` from `other` (a robot link, or -1): counted when it
  /// acts across the sensor, i.e. on a link beyond it from something that is not.
  void addContact(int link, int other, const Eigen::Vector3d& force_world,
                  const Eigen::Vector3d& point_world, bool pushing);
  /// Newton-Euler of the links beyond the sensor: what they push on the arm is the contact wrench
  /// plus their weight minus their rate of momentum. Writes state's ft_* fields.
  void finishStep(const Eigen::Vector3d& gravity_world, SimState& state) const;

 private:
  int link_ = -1;
  std::vector<char> distal_;       // per robot link: beyond the sensor
  std::vector<int> distal_links_;  // their indices into robot.links
  std::vector<double> mass_;       // per distal link
  std::vector<Eigen::Vector3d> principal_inertia_;
  std::vector<Eigen::Vector3d> momentum_;  // world, per distal link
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
