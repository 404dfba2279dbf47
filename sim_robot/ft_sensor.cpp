// FtSensorEmulation: the wrench across the F/T sensor by Newton-Euler of the links beyond it.

#include "sim_robot/ft_sensor.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include "sim_robot/bullet_conversions.hpp"

namespace tether {

FtSensorEmulation::FtSensorEmulation(const RobotDescription& robot,
                                     const std::string& sensor_link) {
  const int nf = static_cast<int>(robot.frames.size());
  const int n = static_cast<int>(robot.links.size());
  distal_.assign(nf, 0);
  frame_ = robot.findFrame(sensor_link);
  if (frame_ >= 0) {
    for (int f = 0; f < nf; ++f) {
      for (int g = f; g >= 0; g = robot.frames[g].parent_frame) {
        if (g == frame_) {
          distal_[f] = 1;
          break;
        }
      }
    }
    // A body whose own link is beyond the sensor is a whole piece; the sensor's body, when links
    // before the sensor are merged into it, contributes only its distal links.
    const int sensor_body = robot.frames[frame_].link;
    const int body_frame = robot.findFrame(robot.links[sensor_body].name);
    for (int i = 0; i < n; ++i) {
      const SimLink& link = robot.links[i];
      const bool whole = distal_[robot.findFrame(link.name)] != 0;
      if (whole && link.mass > 0.0) {
        pieces_.push_back(Piece{i, link.mass, Eigen::Vector3d::Zero(),
                                Eigen::Matrix3d(link.principal_inertia.asDiagonal())});
      }
    }
    if (!distal_[body_frame]) {
      CompositeInertia part;
      for (int f = 0; f < nf; ++f) {
        const SimFrame& frame = robot.frames[f];
        if (distal_[f] && frame.link == sensor_body) {
          part.add(frame.mass, frame.com_link, frame.inertia_link);
        }
      }
      if (part.mass > 0.0) {
        const Transform& com_to_link = robot.links[sensor_body].com_to_link;
        const Eigen::Matrix3d& r = com_to_link.rotation;
        pieces_.push_back(Piece{sensor_body, part.mass, com_to_link.transformPoint(part.com),
                                r * part.inertia * r.transpose()});
      }
    }
  }
  const std::size_t d = pieces_.size();
  momentum_.assign(d, Eigen::Vector3d::Zero());
  angular_momentum_.assign(d, Eigen::Vector3d::Zero());
  momentum_rate_.assign(d, Eigen::Vector3d::Zero());
  angular_momentum_rate_.assign(d, Eigen::Vector3d::Zero());
  com_.assign(d, Eigen::Vector3d::Zero());
  omega_local_.resize(n);
  velocity_local_.resize(n);
}

void FtSensorEmulation::updateMomenta(const btMultiBody& body, double dt, bool keep_previous) {
  if (pieces_.empty()) return;
  body.compTreeLinkVelocities(omega_local_.data(), velocity_local_.data());
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const Piece& piece = pieces_[k];
    const int b = RobotDescription::bulletIndex(piece.link);
    const Eigen::Vector3d omega = toEigen(omega_local_[piece.link]);
    const Eigen::Vector3d velocity = toEigen(velocity_local_[piece.link]) + omega.cross(piece.com);
    const Eigen::Vector3d momentum = piece.mass * toEigen(body.localDirToWorld(b, toBt(velocity)));
    const Eigen::Vector3d angular =
        toEigen(body.localDirToWorld(b, toBt(Eigen::Vector3d(piece.inertia * omega))));
    if (keep_previous) {
      momentum_rate_[k] = (momentum - momentum_[k]) / dt;
      angular_momentum_rate_[k] = (angular - angular_momentum_[k]) / dt;
    } else {
      momentum_rate_[k].setZero();
      angular_momentum_rate_[k].setZero();
    }
    momentum_[k] = momentum;
    angular_momentum_[k] = angular;
    com_[k] = toEigen(body.localPosToWorld(b, toBt(piece.com)));
  }
}

void FtSensorEmulation::beginStep(const Transform& sensor_pose_world) {
  sensor_pose_world_ = sensor_pose_world;
  force_.setZero();
  torque_.setZero();
  in_contact_ = false;
}

void FtSensorEmulation::addContact(int frame, int other, const Eigen::Vector3d& force_world,
                                   const Eigen::Vector3d& point_world, bool pushing) {
  if (!distal_[frame] || (other >= 0 && distal_[other])) return;
  force_ += force_world;
  torque_ += (point_world - sensor_pose_world_.translation).cross(force_world);
  in_contact_ = in_contact_ || pushing;
}

void FtSensorEmulation::finishStep(const Eigen::Vector3d& gravity_world, SimState& state) const {
  const Transform& sensor = sensor_pose_world_;
  Eigen::Vector3d force = force_;
  Eigen::Vector3d torque = torque_;
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const Eigen::Vector3d r = com_[k] - sensor.translation;
    const Eigen::Vector3d net = pieces_[k].mass * gravity_world - momentum_rate_[k];
    force += net;
    torque += r.cross(net) - angular_momentum_rate_[k];
  }
  state.ft_in_contact = in_contact_;
  state.ft_sensor_pose_world = sensor;
  state.ft_wrench_sensor.head<3>() = sensor.rotation.transpose() * force;
  state.ft_wrench_sensor.tail<3>() = sensor.rotation.transpose() * torque;
}

}  // namespace tether
