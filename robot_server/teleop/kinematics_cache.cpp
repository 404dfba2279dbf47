#include "robot_server/teleop/kinematics_cache.hpp"

#include <algorithm>
#include <atomic>
#include <utility>

namespace tether {
namespace {

std::atomic<std::uint64_t> next_model_id{1};

struct CacheSlot {
  std::uint64_t id = 0;
  std::unique_ptr<KinematicsCache> cache;
};

}  // namespace

SharedRobotModel::SharedRobotModel(RobotModel model)
    : model_(std::move(model)), id_(next_model_id.fetch_add(1)) {}

KinematicsCache& KinematicsCache::forThread(const SharedRobotModel& model) {
  thread_local std::vector<CacheSlot> slots;
  for (CacheSlot& slot : slots) {
    if (slot.id == model.id()) return *slot.cache;
  }
  slots.push_back({model.id(), std::make_unique<KinematicsCache>(model.model())});
  return *slots.back().cache;
}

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
