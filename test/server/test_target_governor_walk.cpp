// The governor's walking side: the base command passes only while the operator's target is
// followed (every hold zeroes it), and a configured obstacle holds x_d off it where the line from
// the end effector enters its margin, or on the margin's face once the hand is in it; the
// obstacle's keys are checked.

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "robot_server/server/target_governor.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr TimeNs kTick = 2'500'000;

/// A wall x in [2, 2.2] m, y in [-3, 3], z in [0, 2] (F_w), margin 5 cm; the workspace box wide.
SafetySettings wallSafety() {
  SafetySettings safety;
  safety.resume_blend_s = 0.0;  // the operator's target at once
  safety.workspace_min_robot = Eigen::Vector3d::Constant(-10.0);
  safety.workspace_max_robot = Eigen::Vector3d::Constant(10.0);
  safety.obstacle_enabled = true;
  safety.obstacle_min_world = Eigen::Vector3d(2.0, -3.0, 0.0);
  safety.obstacle_max_world = Eigen::Vector3d(2.2, 3.0, 2.0);
  safety.obstacle_margin_m = 0.05;
  return safety;
}

struct Governor {
  explicit Governor(const SafetySettings& safety)
      : governor(safety, false, Eigen::Matrix3d::Identity()) {}
  TargetGovernor governor;
  std::uint64_t seq = 0;
  TimeNs now = 10 * kTick;

  const AppliedTarget& apply(const Eigen::Vector3d& x_d, const Eigen::Vector3d& ee,
                             bool clutch = true, HoldReason forced = HoldReason::kNone) {
    ReceivedTarget received;
    TargetSample& s = received.sample;
    s.seq = ++seq;
    s.stamp_ns = now;
    s.clutch_engaged = clutch;
    s.x_d = x_d;
    s.v_d = Eigen::Vector3d(0.3, 0.0, 0.0);
    s.walk_enabled = true;
    s.base_velocity_robot = Eigen::Vector2d(0.3, -0.1);
    s.base_yaw_rate = 0.2;
    received.received = now;
    now += kTick;
    return governor.update(&received, forced, now, ee, YawFrame{});
  }
};

TEST(TargetGovernorWalk, TheBaseCommandPassesWhileFollowedAndEveryHoldZeroesIt) {
  SafetySettings safety = wallSafety();
  safety.obstacle_enabled = false;
  Governor g(safety);
  const Eigen::Vector3d ee(0.7, 0.0, 0.9);
  const AppliedTarget& followed = g.apply(ee, ee);
  EXPECT_EQ(followed.hold_reason, HoldReason::kNone);
  EXPECT_EQ(followed.base_command, Eigen::Vector3d(0.3, -0.1, 0.2));
  EXPECT_TRUE(followed.operator_walks);
  EXPECT_TRUE(g.apply(ee, ee, false).base_command.isZero(0.0));  // the clutch released
  EXPECT_EQ(g.apply(ee, ee).base_command, Eigen::Vector3d(0.3, -0.1, 0.2));
  EXPECT_TRUE(g.apply(ee, ee, true, HoldReason::kEstop).base_command.isZero(0.0));
  // The stream silent beyond the deadline: the last sample's command is not followed on.
  EXPECT_EQ(g.apply(ee, ee).base_command, Eigen::Vector3d(0.3, -0.1, 0.2));
  g.now += secondsToNs(safety.target_deadline_s) + kTick;
  const AppliedTarget& silent =
      g.governor.update(nullptr, HoldReason::kNone, g.now, ee, YawFrame{});
  EXPECT_EQ(silent.hold_reason, HoldReason::kTargetSilent);
  EXPECT_TRUE(silent.base_command.isZero(0.0));
}

TEST(TargetGovernorWalk, AnObstacleHoldsTheTargetWhereTheLineFromTheHandEntersItsMargin) {
  Governor g(wallSafety());
  // From the hand at (1, 0, 1) to a target beyond the wall at (3, 0.4, 1): the line enters the
  // margin at x = 1.95, a half (0.95 / 2) of the way, so y = 0.19.
  const AppliedTarget& held =
      g.apply(Eigen::Vector3d(3.0, 0.4, 1.0), Eigen::Vector3d(1.0, 0.0, 1.0));
  EXPECT_TRUE(held.obstacle_held);
  EXPECT_TRUE(held.clamped);
  EXPECT_NEAR(held.state.x_d.x(), 1.95, 1e-12);
  EXPECT_NEAR(held.state.x_d.y(), 0.4 * 0.95 / 2.0, 1e-12);
  EXPECT_NEAR(held.state.x_d.z(), 1.0, 1e-12);
  EXPECT_TRUE(held.state.v_d.isZero(0.0));
  EXPECT_EQ(held.base_command, Eigen::Vector3d(0.3, -0.1, 0.2));  // the server drops it
  // The hand in the margin (x 1.97) with the target beyond: held on the margin's face.
  const AppliedTarget& face =
      g.apply(Eigen::Vector3d(3.0, 0.2, 1.0), Eigen::Vector3d(1.97, 0.1, 1.0));
  EXPECT_TRUE(face.obstacle_held);
  EXPECT_EQ(face.state.x_d, Eigen::Vector3d(1.95, 0.1, 1.0));
  // From the margin, a target back away from the wall, or one above it, passes as sent.
  const Eigen::Vector3d back(1.2, 0.0, 1.0);
  EXPECT_FALSE(g.apply(back, Eigen::Vector3d(1.97, 0.0, 1.0)).obstacle_held);
  EXPECT_EQ(g.governor.applied().state.x_d, back);
  const Eigen::Vector3d above(2.1, 0.0, 2.2);
  EXPECT_FALSE(g.apply(above, Eigen::Vector3d(1.5, 0.0, 2.1)).obstacle_held);
  EXPECT_EQ(g.governor.applied().state.x_d, above);
  // Without the obstacle the target passes through.
  SafetySettings open = wallSafety();
  open.obstacle_enabled = false;
  Governor free(open);
  EXPECT_EQ(free.apply(Eigen::Vector3d(3.0, 0.4, 1.0), Eigen::Vector3d(1.0, 0.0, 1.0)).state.x_d,
            Eigen::Vector3d(3.0, 0.4, 1.0));
}

TEST(TargetGovernorWalk, AHandInsideTheObstacleIsSaidOnceEachTimeItIsFoundThere) {
  test::LogCapture log;
  Governor g(wallSafety());
  const auto said = [&] {
    return log.linesWith("is inside the obstacle", spdlog::level::warn);
  };
  const Eigen::Vector3d inside(2.1, 0.0, 1.0), outside(1.5, 0.0, 1.0), target(3.0, 0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_FALSE(g.apply(target, inside).obstacle_held);  // not held off it: it is in it
  }
  ASSERT_EQ(said().size(), 1u);
  EXPECT_EQ(said()[0],
            "robot_server: the end effector (2.100, 0.000, 1.000) is inside the obstacle "
            "(safety.obstacle_*_world): its target is not held off it");
  // Out by another way than the margin's face (the target back away from the wall), then in again.
  EXPECT_FALSE(g.apply(outside, outside).obstacle_held);
  g.apply(target, inside);
  EXPECT_EQ(said().size(), 2u);
}

TEST(TargetGovernorWalk, AnObstacleWhoseMaxDoesNotExceedItsMinIsRefusedNamingTheKey) {
  SafetySettings safety = wallSafety();
  safety.obstacle_max_world.y() = -3.0;
  try {
    safety.validate();
    FAIL() << "accepted an empty obstacle";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("safety.obstacle_max_world must exceed", 0), 0u)
        << e.what();
  }
  safety.obstacle_enabled = false;  // off, the box is not read
  EXPECT_NO_THROW(safety.validate());
}

}  // namespace
}  // namespace tether
