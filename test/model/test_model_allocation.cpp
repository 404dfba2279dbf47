// The algorithms allocate nothing once RobotData exists: every heap allocation is counted
// (test/util/allocation_counter: malloc, calloc, realloc and operator new).

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "test/model/model_test_util.hpp"
#include "test/util/allocation_counter.hpp"

namespace tether {
namespace {

TEST(ModelAllocation, AlgorithmsAllocateNothingAfterConstruction) {
  const RobotModel model = RobotModel::fromUrdf(test::quadrupedUrdf(), BaseType::kFloating);
  RobotData data(model);
  std::mt19937 rng(59);
  const Eigen::VectorXd q = test::randomConfiguration(model, rng);
  const Eigen::VectorXd v = test::randomVector(model.nv, 1.0, rng);
  const Eigen::VectorXd a = test::randomVector(model.nv, 1.0, rng);
  const std::vector<FrameWrench> wrenches = {
      {model.frameIndex("ee"), test::randomVector(6, 1, rng)}};
  const std::size_t before = test::allocationCount();
  computeFrameJacobians(model, data, q);
  const double ee_x = data.frame_placement[model.frameIndex("ee")].translation.x();
  centerOfMass(model, data, q);
  jacobianCenterOfMass(model, data, q);
  crba(model, data, q);
  rnea(model, data, q, v, a, std::span<const FrameWrench>(wrenches));
  nonLinearEffects(model, data, q, v);
  computeGeneralizedGravity(model, data, q);
  ccrba(model, data, q, v);
  const std::size_t after = test::allocationCount();
  EXPECT_EQ(after - before, 0u);
  // The counter does count: building another workspace allocates.
  { RobotData other(model); }
  EXPECT_GT(test::allocationCount(), after);
  EXPECT_TRUE(std::isfinite(ee_x));
}

}  // namespace
}  // namespace tether
