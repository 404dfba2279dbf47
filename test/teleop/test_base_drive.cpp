// The base follower driven by the operator's base command (wire version 4) and halted by a hold:
// the reference moves at the commanded velocity at once (the ramp's closed form), the base keeps
// the hand at the target the station moved, the gait stops on a cycle boundary when the command
// ends, and a halt brakes the reference to rest and stands the robot on the next boundary.

#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "robot_server/teleop/base_follower.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDt = 0.0025;
constexpr double kPeriod = 0.7;

const LeggedOcp& walkingOcp() {
  static const LeggedOcp ocp = [] {
    LeggedTaskSettings s;
    s.gait.period = kPeriod;
    s.gait.duty = 0.65;
    s.gait.swing_height = 0.05;
    WalkSettings w;
    w.enabled = true;
    return buildLeggedOcp(test::quadrupedSetup(), s, ControllerMode::kAugmented, w);
  }();
  return ocp;
}

const WalkSettings& walkSettings() {
  return walkingOcp().walk->model().settings;
}

/// The follower on a base that follows its reference exactly; the target at the nominal end
/// effector of the base's start, moved by `target_speed` along x (as the station moves it with
/// the commanded motion).
struct DriveRun {
  std::shared_ptr<WalkPlanBoard> board = walkingOcp().walk;
  BaseFollower follower{board, kDt};
  BaseMeasurement base;
  Eigen::Matrix3Xd feet = Eigen::Matrix3Xd::Zero(3, 4);
  double t = 1.0;
  Eigen::Vector3d x_d;

  DriveRun() {
    const Eigen::Vector2d ee = walkingOcp().walk->model().ee_offset;
    x_d = Eigen::Vector3d(ee.x(), ee.y(), 0.9);
  }

  /// seconds of the command (F_r), the target moved by target_velocity (F_w) meanwhile.
  void run(double seconds, const Eigen::Vector3d& command, const Eigen::Vector3d& target_velocity,
           bool halt = false) {
    for (const double end = t + seconds - 1e-9; t < end; t += kDt) {
      BaseDrive drive;
      drive.command = command;
      drive.halt = halt;
      const WalkPlan& p = follower.update(t, base, feet, x_d, target_velocity, drive);
      base.pose = p.base.pose;
      base.velocity = p.base.rate.head<2>();
      x_d += target_velocity * kDt;
    }
  }
};

TEST(BaseDrive, TheCommandMovesTheReferenceAtOnceAtItsVelocityRampedByTheAcceleration) {
  const WalkSettings& w = walkSettings();
  DriveRun r;
  const double v = 0.3;
  r.run(kDt, Eigen::Vector3d(v, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(r.follower.walking());
  EXPECT_TRUE(r.follower.commanded());
  EXPECT_NEAR(r.follower.plan().trot.start, 1.0 + w.lead_time, 1e-12);
  r.run(2.0 - kDt, Eigen::Vector3d(v, 0.0, 0.0), Eigen::Vector3d::Zero());
  // Still during the lead time, ramped at w.acceleration from the trot's start, then at v:
  // x(T) = v (T - lead) - v^2 / (2 a), to a tick's step of the ramp.
  const double T = r.t - 1.0;
  const double expected = v * (T - w.lead_time) - v * v / (2.0 * w.acceleration);
  EXPECT_NEAR(r.base.pose.x(), expected, v * kDt);
  EXPECT_NEAR(r.base.pose.y(), 0.0, 1e-12);
  EXPECT_NEAR(r.follower.plan().base.rate.x(), v, 1e-12);
  // A command in F_r turned 90 degrees left goes along +y in F_w; beyond walk.speed it is capped.
  DriveRun turned;
  turned.base.pose.z() = M_PI / 2.0;
  turned.run(2.0, Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(turned.follower.plan().base.rate.head<2>().norm(), w.speed, 1e-12);
  EXPECT_NEAR(turned.follower.plan().base.rate.x(), 0.0, 1e-12);
  EXPECT_GT(turned.base.pose.y(), 0.5);
  // A yaw rate turns the reference at it.
  DriveRun yawing;
  yawing.run(2.0, Eigen::Vector3d(0.0, 0.0, 0.4), Eigen::Vector3d::Zero());
  const double T_yaw = yawing.t - 1.0;
  const double yaw = 0.4 * (T_yaw - w.lead_time) - 0.4 * 0.4 / (2.0 * w.yaw_acceleration);
  EXPECT_NEAR(yawing.base.pose.z(), yaw, 0.4 * kDt);
}

TEST(BaseDrive, DrivenTheBaseKeepsTheHandAtTheMovedTargetAndStandsUnderItAfter) {
  // The station commands 0.3 m/s and moves the target with it; 1.5 s on, the driven base is
  // behind the target's motion by the lead time's and the ramp's distance, no more.
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  DriveRun driven, following;
  const Eigen::Vector2d ee = walkingOcp().walk->model().ee_offset;
  driven.run(1.5, v, v);
  following.run(1.5, Eigen::Vector3d::Zero(), v);
  const double driven_lag = driven.x_d.x() - ee.x() - driven.base.pose.x();
  const double following_lag = following.x_d.x() - ee.x() - following.base.pose.x();
  // Driven: the lead time and the ramp, v lead + v^2 / 2a = 0.045 + 0.045 m.
  const WalkSettings& w = walkSettings();
  EXPECT_NEAR(driven_lag, v.x() * w.lead_time + v.x() * v.x() / (2.0 * w.acceleration), 1e-3);
  std::printf("base behind the moved target 1.5 s on: driven %.4f m, following the target %.4f m\n",
              driven_lag, following_lag);
  // The command ends (the station stops the target): the base settles under the target, the
  // hand at it, and the trot stops on a cycle boundary; one walk in all.
  double stop = kInf;
  for (int i = 0; i < 2000 && driven.follower.walking(); ++i) {
    driven.run(kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    stop = std::min(stop, driven.follower.plan().trot.stop);
  }
  EXPECT_FALSE(driven.follower.walking());
  EXPECT_NEAR(driven.base.pose.x(), driven.x_d.x() - ee.x(), 1e-9);
  ASSERT_LT(stop, kInf);
  const double cycles = (stop - (1.0 + w.lead_time)) / kPeriod;
  EXPECT_NEAR(cycles, std::round(cycles), 1e-9);
  EXPECT_EQ(driven.follower.walksStarted(), 1u);
}

TEST(BaseDrive, ASidewaysCommandStrafesWhereFollowingTheMovedTargetTurnsTheBase) {
  // The station strafes the target 0.6 m to the left at 0.3 m/s. Driven, the base steps sideways
  // facing ahead as it was, and settles under the target without turning; following the target
  // alone, it turns to face it.
  const Eigen::Vector3d v(0.0, 0.3, 0.0);
  DriveRun driven, following;
  driven.run(2.0, v, v);
  following.run(2.0, Eigen::Vector3d::Zero(), v);
  for (DriveRun* r : {&driven, &following}) {
    for (int i = 0; i < 4000 && r->follower.walking(); ++i) {
      r->run(kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    }
    EXPECT_FALSE(r->follower.walking());
  }
  std::printf("strafing 0.6 m: driven yaw %.4f rad, following the target yaw %.4f rad\n",
              driven.base.pose.z(), following.base.pose.z());
  EXPECT_EQ(driven.base.pose.z(), 0.0);
  const Eigen::Vector2d ee = walkingOcp().walk->model().ee_offset;
  EXPECT_NEAR(driven.base.pose.y(), driven.x_d.y() - ee.y(), 1e-9);
  EXPECT_NEAR(driven.base.pose.x(), 0.0, 1e-12);
  EXPECT_GT(std::abs(following.base.pose.z()), 0.1);
}

TEST(BaseDrive, AHaltBrakesTheReferenceToRestAndStandsOnTheNextCycleBoundary) {
  const WalkSettings& w = walkSettings();
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  DriveRun r;
  r.run(1.5, v, v);
  const double halted_at = r.t;
  const double x_at_halt = r.base.pose.x();
  double at_rest = kInf, stop = kInf;
  for (int i = 0; i < 2000 && r.follower.walking(); ++i) {
    r.run(kDt, v, v, true);  // the command still there: the halt wins
    if (r.follower.plan().base.rate.isZero(0.0)) at_rest = std::min(at_rest, r.t);
    stop = std::min(stop, r.follower.plan().trot.stop);
  }
  EXPECT_FALSE(r.follower.walking());
  // Braking at w.acceleration from v: v / a seconds, v^2 / 2a metres (a tick's step).
  EXPECT_NEAR(at_rest - halted_at, v.x() / w.acceleration, 2.0 * kDt);
  EXPECT_NEAR(r.base.pose.x() - x_at_halt, v.x() * v.x() / (2.0 * w.acceleration), v.x() * kDt);
  // Stopped on the first cycle boundary a lead time past the rest (at_rest is the tick after).
  const double start = 1.0 + w.lead_time;
  ASSERT_LT(stop, kInf);
  const double cycles = (stop - start) / kPeriod;
  EXPECT_NEAR(cycles, std::round(cycles), 1e-9);
  EXPECT_GE(stop, at_rest - kDt + w.lead_time - 1e-9);
  EXPECT_LT(stop, at_rest + w.lead_time + kPeriod);
  // Halted, no walk starts, whatever is commanded or wherever the target is.
  r.x_d.x() += 1.0;
  r.run(1.0, v, Eigen::Vector3d::Zero(), true);
  EXPECT_FALSE(r.follower.walking());
  EXPECT_EQ(r.follower.walksStarted(), 1u);
}

TEST(BaseDrive, AHaltBeforeTheFirstStepCancelsTheStart) {
  DriveRun r;
  r.run(kDt, Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.follower.walking());
  r.run(kDt, Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d::Zero(), true);
  EXPECT_FALSE(r.follower.walking());
  EXPECT_TRUE(std::isinf(r.follower.plan().trot.start));
  EXPECT_EQ(r.base.pose, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace tether
