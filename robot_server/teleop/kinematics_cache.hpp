#pragma once
// Cost and constraint terms are const and called from the solver's worker threads with (t, x, u)
// only; several of them need the same forward kinematics at the same x. KinematicsCache gives each
// thread its own RobotData per model and recomputes kinematics only when the configuration changes.

#include <cstdint>
#include <memory>
#include <vector>

#include "common/model/kinematics.hpp"
#include "common/model/robot_model.hpp"
#include "robot_server/ocp/types.hpp"

namespace tether {

/// A RobotModel shared by the terms of one problem, with a process-unique id for the caches.
class SharedRobotModel {
 public:
  explicit SharedRobotModel(RobotModel model);
  const RobotModel& model() const { return model_; }
  std::uint64_t id() const { return id_; }

 private:
  RobotModel model_;
  std::uint64_t id_;
};

/// One thread's kinematics of one model at the last configuration asked for.
class KinematicsCache {
 public:
  /// The calling thread's cache for model (created on its first use by that thread).
  static KinematicsCache& forThread(const SharedRobotModel& model);

  explicit KinematicsCache(const RobotModel& model);

  /// Frame placements at q (recomputed only when q differs from the last call's).
  void update(ConstVectorRef q);
  const Transform& placement(int frame) const { return data_.frame_placement[frame]; }
  /// World-aligned (linear; angular) Jacobian of the frame at q (6 x nv), computed once per q.
  const RobotData::Matrix6X& jacobian(int frame);
  RobotData& data() { return data_; }

 private:
  const RobotModel& model_;
  RobotData data_;
  Vector q_;
  bool valid_ = false;
  std::vector<char> jacobian_valid_;
};

}  // namespace tether
