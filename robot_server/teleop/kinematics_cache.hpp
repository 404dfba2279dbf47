#pragma once
// The forward kinematics of one robot model at one configuration: frame placements and Jacobians,
// recomputed only when the configuration changes. Several terms of a node need the same kinematics
// at the same x; each solver worker's RobotWorkspace (robot_workspace.hpp) holds one of these,
// shared by the terms it evaluates.

#include <vector>

#include "common/model/kinematics.hpp"
#include "common/model/robot_model.hpp"
#include "robot_server/ocp/types.hpp"

namespace tether {

/// A RobotModel shared by the terms of one problem (they hold it alive).
class SharedRobotModel {
 public:
  explicit SharedRobotModel(RobotModel model);
  const RobotModel& model() const { return model_; }

 private:
  RobotModel model_;
};

/// The kinematics of one model at the last configuration asked for (sized at construction; update
/// and jacobian allocate nothing).
class KinematicsCache {
 public:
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
