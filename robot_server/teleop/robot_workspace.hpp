#pragma once
// The per-worker robot data workspace of a teleoperation problem (Model/Data split): one per solver
// worker, made by the problem's shared-data factory from the robot model, holding the robot's
// kinematics at the node's q and, for a legged robot, the centroidal model quantities at the node's
// (x, u). Each is computed once per (node, x) by the first term that asks and read by the others.
// Terms and systems reach it through the data they create (WorkspaceLink), never through a global.

#include <memory>

#include "robot_server/ocp/problem.hpp"
#include "robot_server/ocp/system.hpp"
#include "robot_server/ocp/term_data.hpp"
#include "robot_server/teleop/centroidal_model.hpp"
#include "robot_server/teleop/kinematics_cache.hpp"

namespace tether {

class RobotWorkspace final : public SharedData {
 public:
  /// Kinematics only (a fixed-base arm).
  explicit RobotWorkspace(std::shared_ptr<const SharedRobotModel> model);
  /// Kinematics and the centroidal quantities of info (a legged robot; info.model is the model).
  explicit RobotWorkspace(const CentroidalModelInfo& info);

  const std::shared_ptr<const SharedRobotModel>& model() const { return model_; }
  KinematicsCache& kinematics() { return kinematics_; }
  /// The kinematics brought to q (nq entries), recomputed only when q changed.
  KinematicsCache& kinematicsAt(ConstVectorRef q);
  /// The centroidal quantities, null for a workspace made without them.
  CentroidalModelCache* centroidal() { return centroidal_.get(); }

  /// Factories for OptimalControlProblem::setSharedDataFactory.
  static OptimalControlProblem::SharedDataFactory factory(
      std::shared_ptr<const SharedRobotModel> model);
  static OptimalControlProblem::SharedDataFactory factory(const CentroidalModelInfo& info);

 private:
  std::shared_ptr<const SharedRobotModel> model_;
  KinematicsCache kinematics_;
  std::unique_ptr<CentroidalModelCache> centroidal_;
};

/// The robot workspace a term's or a system's data reads: the worker's shared one, or (created with
/// no shared data, e.g. a term evaluated alone) one of its own.
class WorkspaceLink {
 public:
  /// Throws std::invalid_argument when shared is not a RobotWorkspace of model.
  WorkspaceLink(SharedData* shared, const std::shared_ptr<const SharedRobotModel>& model);
  /// Also needs the centroidal quantities of info (the same feet) in the shared workspace.
  WorkspaceLink(SharedData* shared, const CentroidalModelInfo& info);

  RobotWorkspace& operator*() const { return *workspace_; }
  RobotWorkspace* operator->() const { return workspace_; }
  /// The centroidal quantities (only for a link made from a CentroidalModelInfo).
  CentroidalModelCache& centroidal() const { return *workspace_->centroidal(); }

 private:
  std::unique_ptr<RobotWorkspace> owned_;
  RobotWorkspace* workspace_ = nullptr;
};

/// The data of a term that reads the robot workspace (kinematic costs, contact constraints).
struct RobotTermData final : TermData {
  explicit RobotTermData(WorkspaceLink link) : workspace(std::move(link)) {}
  WorkspaceLink workspace;
};

/// The data of a system that reads the robot workspace (the centroidal dynamics).
struct RobotSystemData final : SystemData {
  explicit RobotSystemData(WorkspaceLink link) : workspace(std::move(link)) {}
  WorkspaceLink workspace;
};

}  // namespace tether
