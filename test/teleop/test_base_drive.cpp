// The base follower driven by the operator's base command (wire version 4) and halted by a hold:
// the command starts the gait at once and turns the base at its yaw rate, the base goes where
// the target the station moves with the command needs it, the gait stops on a cycle boundary when
// the command ends, and a halt brakes the reference to rest and stands the robot on the next
// boundary. At a keep-out box the reference is held on its face, and from there walks away from
// it and slides along it; a command given just before a scheduled stop walks the base on after it.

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
  Eigen::AlignedBox2d keep_out;  // empty: anywhere
  bool entered = false;          // the reference strictly inside keep_out after a tick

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
      drive.keep_out = keep_out;
      const WalkPlan& p = follower.update(t, base, feet, x_d, target_velocity, drive);
      base.pose = p.base.pose;
      base.velocity = p.base.rate.head<2>();
      x_d += target_velocity * kDt;
      const Eigen::Vector2d ref = p.base.pose.head<2>();
      if (!keep_out.isEmpty() && (ref.array() > keep_out.min().array()).all() &&
          (ref.array() < keep_out.max().array()).all()) {
        entered = true;
      }
    }
  }
};

TEST(BaseDrive, TheCommandStartsTheGaitAtOnceAndTurnsTheBaseAtItsYawRate) {
  const WalkSettings& w = walkSettings();
  // A command with the target left where it is (no station carrying it): the gait starts at
  // once, and the base stays under the target, which is where it must be.
  DriveRun r;
  r.run(kDt, Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(r.follower.walking());
  EXPECT_TRUE(r.follower.commanded());
  EXPECT_NEAR(r.follower.plan().trot.start, 1.0 + w.lead_time, 1e-12);
  r.run(2.0 - kDt, Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(r.base.pose.head<2>().norm(), 0.0, 1e-12);
  // A yaw rate turns the goal's heading at it from the first tick, and the reference follows at
  // the same rate once it has caught up (ramped at w.yaw_acceleration from the trot's start).
  const double yaw_rate = 0.4;
  DriveRun yawing;
  yawing.run(3.0, Eigen::Vector3d(0.0, 0.0, yaw_rate), Eigen::Vector3d::Zero());
  EXPECT_NEAR(yawing.follower.plan().goal.z(), yaw_rate * 3.0, yaw_rate * kDt);
  EXPECT_NEAR(yawing.follower.plan().base.rate.z(), yaw_rate, 2e-3 * yaw_rate);  // discrete ramp
  // Behind the goal by no more than the lead time's turn and the ramp's.
  const double behind = yawing.follower.plan().goal.z() - yawing.base.pose.z();
  EXPECT_GT(behind, 0.0);
  EXPECT_LT(behind, yaw_rate * w.lead_time + yaw_rate * yaw_rate / w.yaw_acceleration);
  // Beyond walk.yaw_rate it is capped.
  DriveRun fast;
  fast.run(3.0, Eigen::Vector3d(0.0, 0.0, 5.0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(fast.follower.plan().base.rate.z(), w.yaw_rate, 1e-9);
}

TEST(BaseDrive, DrivenTheBaseKeepsTheHandAtTheMovedTargetAndStandsUnderItAfter) {
  // The station commands 0.3 m/s and moves the target with it; 1.5 s on, the driven base is where
  // the target's motion needs it, as when it follows the target alone (integrating the command
  // alone left it behind by the lead time's and the ramp's distance, v lead + v^2 / 2a = 9 cm).
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  DriveRun driven, following;
  const Eigen::Vector2d ee = walkingOcp().walk->model().ee_offset;
  driven.run(1.5, v, v);
  following.run(1.5, Eigen::Vector3d::Zero(), v);
  const double driven_lag = driven.x_d.x() - ee.x() - driven.base.pose.x();
  const double following_lag = following.x_d.x() - ee.x() - following.base.pose.x();
  const WalkSettings& w = walkSettings();
  EXPECT_LT(std::abs(driven_lag), 0.015);
  EXPECT_NEAR(driven_lag, following_lag, 0.005);
  // Its gait started with the command, at once.
  EXPECT_NEAR(driven.follower.plan().trot.start, 1.0 + w.lead_time, 1e-12);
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
  const double v_halt = r.follower.plan().base.rate.x();
  EXPECT_GT(v_halt, 0.2);
  double at_rest = kInf, stop = kInf;
  for (int i = 0; i < 2000 && r.follower.walking(); ++i) {
    r.run(kDt, v, v, true);  // the command still there: the halt wins
    if (r.follower.plan().base.rate.isZero(0.0)) at_rest = std::min(at_rest, r.t);
    stop = std::min(stop, r.follower.plan().trot.stop);
  }
  EXPECT_FALSE(r.follower.walking());
  // Braking at w.acceleration from its speed at the halt: v / a seconds, v^2 / 2a metres (a
  // tick's step).
  EXPECT_NEAR(at_rest - halted_at, v_halt / w.acceleration, 2.0 * kDt);
  EXPECT_NEAR(r.base.pose.x() - x_at_halt, v_halt * v_halt / (2.0 * w.acceleration), v_halt * kDt);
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

TEST(BaseDrive, HeldOnAKeepOutsFaceTheBaseWalksAwayFromItAndAlongIt) {
  // A wall ahead (the keep-out from x = 1 m on); driven at it with the target carried beyond, the
  // reference is held on its face, at rest.
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  const Eigen::Vector2d ee = walkingOcp().walk->model().ee_offset;
  const double target_at_face = 1.0 + ee.x();
  const double face = target_at_face - ee.x();  // the goal's x of that target, to the bit
  DriveRun held;
  held.keep_out = Eigen::AlignedBox2d(Eigen::Vector2d(face, -3.0), Eigen::Vector2d(2.0, 3.0));
  held.run(6.0, v, v);
  EXPECT_GT(held.x_d.x() - ee.x(), face + 0.5);  // the station's target went far in
  EXPECT_EQ(held.base.pose.x(), face);
  EXPECT_EQ(held.follower.plan().base.rate.head<2>(), Eigen::Vector2d::Zero());
  EXPECT_TRUE(held.follower.walking());
  EXPECT_FALSE(held.entered);
  // The operator's target back at the hand (as the governor holds it at the wall): driven away
  // from the wall, and along its face, the base moves exactly as if there were no wall.
  held.x_d.head<2>() = Eigen::Vector2d(target_at_face, ee.y());
  const struct {
    Eigen::Vector3d command;
    double along_x, along_y;  // where the base must get to in 2 s, at least
  } drives[] = {{Eigen::Vector3d(-0.3, 0.0, 0.0), -0.3, 0.0},
                {Eigen::Vector3d(0.0, 0.3, 0.0), 0.0, 0.3},
                {Eigen::Vector3d(0.0, -0.3, 0.0), 0.0, -0.3}};
  for (const auto& d : drives) {
    DriveRun walled = held, free = held;
    free.keep_out = Eigen::AlignedBox2d();
    walled.run(2.0, d.command, d.command);
    free.run(2.0, d.command, d.command);
    EXPECT_EQ(walled.base.pose, free.base.pose) << d.command.transpose();
    const Eigen::Vector2d moved = walled.base.pose.head<2>() - held.base.pose.head<2>();
    EXPECT_GT(moved.dot(Eigen::Vector2d(d.along_x, d.along_y).normalized()), 0.3)
        << d.command.transpose();
    EXPECT_LE(walled.base.pose.x(), face);
    EXPECT_FALSE(walled.entered);
  }
  // Following the target alone (no command), a target back from the wall walks the base away.
  DriveRun walled = held, free = held;
  free.keep_out = Eigen::AlignedBox2d();
  walled.x_d.x() = free.x_d.x() = face + ee.x() - 0.5;
  walled.run(3.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  free.run(3.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(walled.base.pose, free.base.pose);
  EXPECT_NEAR(walled.base.pose.x(), face - 0.5, 1e-9);
}

TEST(BaseDrive, AReferenceHeldAtAKeepOutNeverEntersItPushedInForSeconds) {
  // Walls with faces 5 to 8.5 cm from F_w's origin, approached from either side. The operator
  // drives at one; the robot, shoved, is measured past the face while its reference is still 0.3 m
  // short, and takes the reference with it in one step to where the cut goal is (the cut's
  // rounding, from that far, larger than the face's ulp); then driven into it for 3 s. The
  // reference is held on the face, never an ulp inside it (from where it used to walk on through).
  int runs = 0, entered = 0, off_face = 0;
  for (int k = 0; k < 200; ++k) {
    for (const double side : {1.0, -1.0}) {
      const double face = side * (0.05 + 0.000173 * k);
      DriveRun r;
      r.keep_out =
          side > 0.0 ? Eigen::AlignedBox2d(Eigen::Vector2d(face, -3.0), Eigen::Vector2d(5.0, 3.0))
                     : Eigen::AlignedBox2d(Eigen::Vector2d(-5.0, -3.0), Eigen::Vector2d(face, 3.0));
      r.base.pose.x() = face - side * 0.35;
      r.x_d.x() += r.base.pose.x();
      const Eigen::Vector3d v(side * 0.3, 0.0, 0.0);
      r.run(0.3, v, v);
      r.base.pose.x() = face + side * 0.05;  // shoved past it
      r.x_d.x() = face + side * (0.5 + walkingOcp().walk->model().ee_offset.x());
      r.run(kDt, v, v);
      r.run(3.0, v, v);
      ++runs;
      if (r.entered) ++entered;
      if (std::abs(r.base.pose.x() - face) > 1e-9) ++off_face;
    }
  }
  std::printf("%d walks into a keep-out: %d entered it, %d not on its face\n", runs, entered,
              off_face);
  EXPECT_EQ(entered, 0);
  EXPECT_EQ(off_face, 0);
}

TEST(BaseDrive, AReferenceStartingInsideAKeepOutIsLetOutThenHeldOut) {
  // The keep-out about the standing robot (x, y in [-0.5, 0.5] m): driven ahead 3 s, the base walks
  // out of it as with no box; driven back, it is held on the face it left by.
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  DriveRun r, free;
  r.keep_out = Eigen::AlignedBox2d(Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5, 0.5));
  r.run(3.0, v, v);
  free.run(3.0, v, v);
  EXPECT_EQ(r.base.pose, free.base.pose);
  EXPECT_GT(r.base.pose.x(), 0.5);
  r.entered = false;
  r.run(6.0, -v, -v);
  EXPECT_EQ(r.base.pose.x(), 0.5);
  EXPECT_FALSE(r.entered);
}

TEST(BaseDrive, DrivenJustBeforeAScheduledStopTheTrotStartsAgainAndTheBaseMoves) {
  // The base walks 0.4 m to a target and its stop is scheduled on a cycle boundary; the operator
  // drives it at 0.3 m/s half a lead time before that stop (too late to cancel it: the feet are
  // landing). The trot stops, starts again a lead time on, and the base moves at the command.
  const WalkSettings& w = walkSettings();
  const Eigen::Vector2d ee = walkingOcp().walk->model().ee_offset;
  DriveRun r;
  r.x_d.x() = 0.4 + ee.x();
  for (int i = 0; i < 4000 && !(r.follower.plan().trot.stop < kInf); ++i) {
    r.run(kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  }
  const double stop = r.follower.plan().trot.stop;
  ASSERT_LT(stop, kInf);
  r.run(stop - 0.5 * w.lead_time - r.t, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.follower.walking());
  ASSERT_EQ(r.follower.plan().trot.stop, stop);
  const double driven_at = r.t;
  const Eigen::Vector3d v(0.3, 0.0, 0.0);
  double restart = kInf, rest_from = kInf, rest_to = -kInf;
  while (r.t < stop + 5.0) {
    r.run(kDt, v, v);
    const WalkPlan& p = r.follower.plan();
    if (p.trot.start > stop && restart == kInf) restart = p.trot.start;
    if (p.base.rate.x() == 0.0) {
      rest_from = std::min(rest_from, r.t);
      rest_to = std::max(rest_to, r.t);
    }
  }
  std::printf(
      "driven %.3f s before a stop: the trot again from %.3f s after it; the reference at rest "
      "from %.3f to %.3f s after it\n",
      stop - driven_at, restart - stop, rest_from - stop, rest_to - stop);
  // The stop kept (every foot down at it), the new start a lead time after the stop at the least.
  ASSERT_LT(restart, kInf);
  EXPECT_GE(restart, stop + w.lead_time - 1e-9);
  EXPECT_LT(restart, stop + w.lead_time + 2.0 * kDt);
  EXPECT_EQ(r.follower.walksStarted(), 2u);
  // At rest only until the new start; 5 s on at the command's speed, leading the moved target as
  // a base driven as long from standing does.
  EXPECT_LT(rest_to, restart + kDt);
  DriveRun standing;
  standing.run(5.0, v, v);
  const double lead = r.base.pose.x() - (r.x_d.x() - ee.x());
  const double standing_lead = standing.base.pose.x() - (standing.x_d.x() - ee.x());
  std::printf(
      "5 s on: rate %.4f m/s, leading the target by %.4f m (driven from standing: %.4f m/s, %.4f "
      "m)\n",
      r.follower.plan().base.rate.x(), lead, standing.follower.plan().base.rate.x(), standing_lead);
  EXPECT_NEAR(r.follower.plan().base.rate.x(), v.x(), 0.005);
  EXPECT_NEAR(lead, standing_lead, 0.005);
}

}  // namespace
}  // namespace tether
