#include "robot_server/teleop/kinematics_cache.hpp"

#include <algorithm>
#include <utility>

namespace tether {

SharedRobotModel::SharedRobotModel(RobotModel model) : model_(std::move(model)) {}

KinematicsCache::KinematicsCache(const RobotModel& model)
    : model_(model),
      data_(model),
      q_(Vector::Zero(model.nq)),
      jacobian_valid_(static_cast<std::size_t>(model.numFrames()), 0) {}

void KinematicsCache::update(ConstVectorRef q) {
  if (valid_ && q == q_) return;
  q_ = q;
  forwardKinematics(model_, data_, q_);
  updateFramePlacements(model_, data_);
  std::fill(jacobian_valid_.begin(), jacobian_valid_.end(), 0);
  valid_ = true;
}

const RobotData::Matrix6X& KinematicsCache::jacobian(int frame) {
  char& done = jacobian_valid_[static_cast<std::size_t>(frame)];
  if (!done) {
    frameJacobian(model_, data_, frame);
    done = 1;
  }
  return data_.frame_jacobian[static_cast<std::size_t>(frame)];
}

}  // namespace tether
