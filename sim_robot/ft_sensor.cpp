// FtSensorEmulation: the wrench across the F/T sensor by Newton-Euler of the links beyond it.

#include "sim_robot/ft_sensor.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "sim_robot/bullet_conversions.hpp"

namespace tether {

FtSensorEmulation::FtSensorEmulation(const RobotDescription& robot,
                                     const std::string& sensor_link) {
  const int n = static_cast<int>(robot.links.size());
  distal_.assign(n, 0);
  link_ = robot.findLink(sensor_link);
  if (link_ >= 0) {
    for (int i = 0; i < n; ++i) {
      for (int j = i; j >= 0; j = robot.links[j].parent) {
        if (j == link_) {
          distal_[i] = 1;
          distal_links_.push_back(i);
          break;
        }
      }
    }
  }
  for (const int link : distal_links_) {
    mass_.push_back(robot.links[link].mass);
    principal_inertia_.push_back(robot.links[link].principal_inertia);
  }
  const std::size_t d = distal_links_.size();
  momentum_.assign(d, Eigen::Vector3d::Zero());
  angular_momentum_.assign(d, Eigen::Vector3d::Zero());
  momentum_rate_.assign(d, Eigen::Vector3d::Zero());
  angular_momentum_rate_.assign(d, Eigen::Vector3d::Zero());
  com_.assign(d, Eigen::Vector3d::Zero());
  omega_local_.resize(n);
  velocity_local_.resize(n);
}

void FtSensorEmulation::updateMomenta(const btMultiBody& body, double dt, bool keep_previous) {
  if (distal_links_.empty()) return;
  body.compTreeLinkVelocities(omega_local_.data(), velocity_local_.data());
  for (std::size_t k = 0; k < distal_links_.size(); ++k) {
    const int link = distal_links_[k];
    const int b = RobotDescription::bulletIndex(link);
    const btVector3 inertia = toBt(principal_inertia_[k]);
    const Eigen::Vector3d momentum =
        mass_[k] * toEigen(body.localDirToWorld(b, velocity_local_[link]));
    const Eigen::Vector3d angular = toEigen(body.localDirToWorld(b, inertia * omega_local_[link]));
    if (keep_previous) {
      momentum_rate_[k] = (momentum - momentum_[k]) / dt;
      angular_momentum_rate_[k] = (angular - angular_momentum_[k]) / dt;
    } else {
      momentum_rate_[k].setZero();
      angular_momentum_rate_[k].setZero();
    }
    momentum_[k] = momentum;
    angular_momentum_[k] = angular;
    com_[k] = toEigen(body.localPosToWorld(b, btVector3(0, 0, 0)));
  }
}

void FtSensorEmulation::beginStep(const Transform& sensor_pose_world) {
  sensor_pose_world_ = sensor_pose_world;
  force_.setZero();
  torque_.setZero();
  in_contact_ = false;
}

void FtSensorEmulation::addContact(int link, int other, const Eigen::Vector3d& force_world,
                                   const Eigen::Vector3d& point_world, bool pushing) {
  if (!distal_[link] || (other >= 0 && distal_[other])) return;
  force_ += force_world;
  torque_ += (point_world - sensor_pose_world_.translation).cross(force_world);
  in_contact_ = in_contact_ || pushing;
}

void FtSensorEmulation::finishStep(const Eigen::Vector3d& gravity_world, SimState& state) const {
  const Transform& sensor = sensor_pose_world_;
  Eigen::Vector3d force = force_;
  Eigen::Vector3d torque = torque_;
  for (std::size_t k = 0; k < distal_links_.size(); ++k) {
    const Eigen::Vector3d r = com_[k] - sensor.translation;
    const Eigen::Vector3d net = mass_[k] * gravity_world - momentum_rate_[k];
    force += net;
    torque += r.cross(net) - angular_momentum_rate_[k];
  }
  state.ft_in_contact = in_contact_;
  state.ft_sensor_pose_world = sensor;
  state.ft_wrench_sensor.head<3>() = sensor.rotation.transpose() * force;
  state.ft_wrench_sensor.tail<3>() = sensor.rotation.transpose() * torque;
}

}  // namespace tether
