// The algorithms allocate nothing once RobotData exists: global operator new is counted.

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "test/model/model_test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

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
  const long before = g_allocations.load();
  computeFrameJacobians(model, data, q);
  const double ee_x = data.frame_placement[model.frameIndex("ee")].translation.x();
  centerOfMass(model, data, q);
  jacobianCenterOfMass(model, data, q);
  crba(model, data, q);
  rnea(model, data, q, v, a, std::span<const FrameWrench>(wrenches));
  nonLinearEffects(model, data, q, v);
  computeGeneralizedGravity(model, data, q);
  ccrba(model, data, q, v);
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  // The counter does count: building another workspace allocates.
  { RobotData other(model); }
  EXPECT_GT(g_allocations.load(), after);
  EXPECT_TRUE(std::isfinite(ee_x));
}

}  // namespace
}  // namespace tether
