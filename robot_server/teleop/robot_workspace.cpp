#include "robot_server/teleop/robot_workspace.hpp"

#include <stdexcept>
#include <utility>

namespace tether {

RobotWorkspace::RobotWorkspace(std::shared_ptr<const SharedRobotModel> model)
    : model_(std::move(model)), kinematics_(model_->model()) {}

RobotWorkspace::RobotWorkspace(const CentroidalModelInfo& info)
    : model_(info.model),
      kinematics_(model_->model()),
      centroidal_(std::make_unique<CentroidalModelCache>(info)) {}

KinematicsCache& RobotWorkspace::kinematicsAt(ConstVectorRef q) {
  kinematics_.update(q);
  return kinematics_;
}

OptimalControlProblem::SharedDataFactory RobotWorkspace::factory(
    std::shared_ptr<const SharedRobotModel> model) {
  return [model = std::move(model)]() -> std::unique_ptr<SharedData> {
    return std::make_unique<RobotWorkspace>(model);
  };
}

OptimalControlProblem::SharedDataFactory RobotWorkspace::factory(const CentroidalModelInfo& info) {
  return [info]() -> std::unique_ptr<SharedData> {
    return std::make_unique<RobotWorkspace>(info);
  };
}

namespace {

RobotWorkspace* sharedWorkspace(SharedData* shared, const SharedRobotModel* model) {
  if (!shared) return nullptr;
  auto* workspace = dynamic_cast<RobotWorkspace*>(shared);
  if (!workspace || workspace->model().get() != model) {
    throw std::invalid_argument(
        "teleop: a robot term's shared data must be the RobotWorkspace of its model");
  }
  return workspace;
}

}  // namespace

WorkspaceLink::WorkspaceLink(SharedData* shared,
                             const std::shared_ptr<const SharedRobotModel>& model)
    : workspace_(sharedWorkspace(shared, model.get())) {
  if (!workspace_) {
    owned_ = std::make_unique<RobotWorkspace>(model);
    workspace_ = owned_.get();
  }
}

WorkspaceLink::WorkspaceLink(SharedData* shared, const CentroidalModelInfo& info)
    : workspace_(sharedWorkspace(shared, info.model.get())) {
  if (!workspace_) {
    owned_ = std::make_unique<RobotWorkspace>(info);
    workspace_ = owned_.get();
  }
  const CentroidalModelCache* centroidal = workspace_->centroidal();
  if (!centroidal || centroidal->info().foot_frames != info.foot_frames) {
    throw std::invalid_argument(
        "teleop: a centroidal term's shared data must hold the centroidal model of its feet");
  }
}

}  // namespace tether
