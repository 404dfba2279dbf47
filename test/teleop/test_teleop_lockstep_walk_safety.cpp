// Walking safely, end to end in lockstep on the in-process simulator with the deployed settings and
// walk.enabled: the operator's base command walks the robot; the workspace box goes with the base;
// an e-stop mid-walk lands the swing feet and stands before the safe stop; a lost link mid-walk
// stops the gait and holds; driven at a wall (a configured obstacle) neither the hand nor the base
// goes through it; a walking mismatch between the ends is said. Every figure is the
// simulator's ground truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test/server/server_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

/// The nominal end effector (the hold's x_d of an unmoved robot).
const Eigen::Vector3d kEe(0.766, 0.0, 0.981);
constexpr double kNominalHeight = 0.55;  // m, the quadruped's standing base height

/// The quadruped walking on the simulator, an operator station driving it.
struct DrivenRobot {
  explicit DrivenRobot(const std::function<void(ServerSettings&)>& adapt = {})
      : settings([&] {
          ServerSettings s = test::serverSettingsFor(test::kQuadrupedUrdf);
          s.walk.enabled = true;
          if (adapt) adapt(s);
          return s;
        }()) {}

  ServerSettings settings;
  test::LockstepRig rig{settings,
                        [this] {
                          SimSettings sim = test::simSettingsFor(*settings.robot);
                          sim.block_enabled = false;
                          return sim;
                        }(),
                        true};
  Eigen::Vector3d x_d = kEe;  // the station's target, moved with the commanded motion (F_w)
  double min_height = std::numeric_limits<double>::infinity();

  /// One target as the station sends it: x_d, v_d and the base command (F_r, yaw 0 here).
  void send(const Eigen::Vector3d& x, const Eigen::Vector3d& v, const Eigen::Vector2d& command) {
    tether_TeleopTarget m = rig.target(x, v);  // walk_enabled: the rig's robot walks
    m.base_velocity_robot[0] = command.x();
    m.base_velocity_robot[1] = command.y();
    rig.server().receiveTarget(m, rig.clock().now());
  }
  /// seconds of the operator commanding `command` (m/s, F_r = F_w at yaw 0) and moving its target
  /// with it; after_tick looks after each WBC tick.
  void drive(double seconds, const Eigen::Vector2d& command,
             const std::function<void()>& after_tick = {}) {
    const Eigen::Vector3d v(command.x(), command.y(), 0.0);
    double last = rig.now();
    rig.run(
        seconds,
        [&](double t) {
          x_d += v * (t - last);
          last = t;
          send(x_d, v, command);
        },
        [&] {
          look();
          if (after_tick) after_tick();
        });
  }
  /// seconds without a target (the link lost, or after an e-stop the operator's last one held).
  void idle(double seconds, const std::function<void()>& after_tick = {}) {
    rig.run(seconds, {}, [&] {
      look();
      if (after_tick) after_tick();
    });
  }
  void look() { min_height = std::min(min_height, rig.world().linkPose("base").translation.z()); }
  bool allFeetDown() const {
    for (const auto& foot : rig.world().state().feet) {
      if (!foot.in_contact) return false;
    }
    return true;
  }
  Eigen::Vector3d base() const { return rig.world().linkPose("base").translation; }
  const BaseFollower& follower() const { return *rig.server().follower(); }
};

TEST(TeleopLockstepWalkSafety, TheCommandWalksTheBaseTheBoxGoesWithItAndALostLinkStandsIt) {
  DrivenRobot r;
  r.rig.run(0.5);
  const Eigen::Vector3d start = r.base();
  // 0.3 m/s ahead for 5 s, the target carried with the command as the station carries it. The
  // reference goes where the target will be (x_d + T v_d under the nominal end effector), waiting
  // while the base lags it by more than walk.max_lag; the base follows within that.
  const double x_d_start = r.x_d.x();
  r.drive(5.0, Eigen::Vector2d(0.3, 0.0));
  EXPECT_TRUE(r.follower().walking());
  EXPECT_TRUE(r.follower().commanded());
  const double walked = r.base().x() - start.x();
  const double reference = r.follower().plan().base.pose.x() - start.x();
  const double ahead = r.x_d.x() - x_d_start + r.settings.walk.preview_time * 0.3;
  std::printf(
      "driven 5 s at 0.3 m/s: the reference went %.3f m (where the target will be: %.3f m), the "
      "base %.3f m, y %.4f m\n",
      reference, ahead, walked, r.base().y() - start.y());
  EXPECT_LE(reference, ahead + 1e-6);
  EXPECT_LT(reference - walked, r.settings.walk.max_lag + 0.02);
  EXPECT_GT(walked, 1.0);
  EXPECT_NEAR(r.base().y() - start.y(), 0.0, 0.05);

  // The workspace box is about the base: 10 cm beyond its front face is clamped to the face where
  // the base is now, a metre on from where it started.
  const std::uint64_t clamped_before = r.rig.server().counters().targets_clamped;
  const double front = r.settings.safety.workspace_max_robot.x();
  r.rig.run(
      r.rig.server().tickPeriod() * 1e-9,
      [&](double) {
        const Eigen::Vector3d base = r.rig.server().lastTick().base_position;
        r.send(Eigen::Vector3d(base.x() + front + 0.1, base.y(), kEe.z()), Eigen::Vector3d::Zero(),
               Eigen::Vector2d(0.3, 0.0));
      },
      [] {});
  const TickRecord& tick = r.rig.server().lastTick();
  EXPECT_GT(tick.base_position.x() - start.x(), 1.0);
  // In F_r (the base's yaw), the target sits on the front face.
  const Eigen::Vector2d in_robot = Eigen::Rotation2Dd(-tick.base_yaw).toRotationMatrix() *
                                   (tick.x_d - tick.base_position).head<2>();
  EXPECT_NEAR(in_robot.x(), front, 1e-9);
  EXPECT_GT(r.rig.server().counters().targets_clamped, clamped_before);

  // The link is lost: after the deadline the robot holds, the gait stops on a cycle boundary
  // with every foot down, and the robot stays where it stood.
  double stood_at = std::nan("");
  const double lost_at = r.rig.now();
  r.idle(2.0, [&] {
    if (std::isnan(stood_at) && !r.follower().walking()) stood_at = r.rig.now();
  });
  ASSERT_FALSE(std::isnan(stood_at)) << "still walking 2 s after the link was lost";
  const double stand_delay = stood_at - lost_at;
  // The deadline, braking from 0.3 m/s, a lead time, and at most a trot period.
  EXPECT_LT(stand_delay, 0.1 + 0.3 + 0.15 + 0.7 + 0.05);
  EXPECT_EQ(r.rig.server().mode(), ServerMode::kHold);
  const Eigen::Vector3d stood = r.base();
  r.idle(1.5);
  EXPECT_TRUE(r.allFeetDown());
  EXPECT_FALSE(r.follower().walking());
  EXPECT_LT((r.base() - stood).head<2>().norm(), 0.02);
  EXPECT_GT(r.min_height, 0.8 * kNominalHeight);
  std::printf("link lost mid-walk: standing %.3f s after, then moved %.4f m in 1.5 s\n",
              stand_delay, (r.base() - stood).head<2>().norm());
}

TEST(TeleopLockstepWalkSafety, AnEstopMidWalkLandsTheFeetAndStandsBeforeTheSafeStop) {
  DrivenRobot r;
  r.rig.run(0.5);
  r.drive(1.6, Eigen::Vector2d(0.3, 0.0));
  ASSERT_TRUE(r.follower().walking());
  // The e-stop comes mid-stride: some foot in the air.
  int guard = 0;
  while (r.allFeetDown() && guard++ < 400) r.drive(0.0025, Eigen::Vector2d(0.3, 0.0));
  ASSERT_FALSE(r.allFeetDown());
  const double estop_at = r.rig.now();
  r.rig.server().setEstop(true);
  double stop_at = std::nan("");
  bool feet_down_at_stop = false;
  double base_speed_at_stop = 0.0;
  r.drive(3.0, Eigen::Vector2d(0.3, 0.0), [&] {  // the operator still commands: the stop wins
    if (!std::isnan(stop_at) || r.rig.server().lastTick().stop_phase == StopPhase::kOff) return;
    stop_at = r.rig.now();
    feet_down_at_stop = r.allFeetDown() && !r.follower().walking();
    base_speed_at_stop = r.rig.world().state().base_linear_velocity_world.head<2>().norm();
  });
  ASSERT_FALSE(std::isnan(stop_at)) << "no safe stop 3 s after the e-stop";
  std::printf(
      "e-stop mid-walk: the safe stop %.3f s after, every foot down %d, base at %.3f m/s then\n",
      stop_at - estop_at, feet_down_at_stop ? 1 : 0, base_speed_at_stop);
  EXPECT_TRUE(feet_down_at_stop);
  EXPECT_LT(stop_at - estop_at, 0.3 + 0.15 + 0.7 + 0.05);
  EXPECT_GT(stop_at - estop_at, 0.0);
  EXPECT_EQ(r.rig.server().mode(), ServerMode::kSafeStop);
  EXPECT_EQ(r.follower().walksStarted(), 1u);
  EXPECT_GT(r.min_height, 0.8 * kNominalHeight);
  EXPECT_LT(base_speed_at_stop, 0.15);
}

TEST(TeleopLockstepWalkSafety, DrivenAtAWallNeitherTheHandNorTheBaseGoesThroughIt) {
  // A wall 1.5 m ahead of the hand's start (x in [2.25, 2.45] m, F_w), 5 cm margin; the operator
  // drives 0.3 m/s towards it for 8 s, its target (moved with the command) far beyond.
  constexpr double kWallFront = 2.25, kMargin = 0.05;
  DrivenRobot r([=](ServerSettings& s) {
    s.safety.obstacle_enabled = true;
    s.safety.obstacle_min_world = Eigen::Vector3d(kWallFront, -3.0, 0.0);
    s.safety.obstacle_max_world = Eigen::Vector3d(kWallFront + 0.2, 3.0, 2.0);
    s.safety.obstacle_margin_m = kMargin;
  });
  r.rig.run(0.5);
  double max_x_d = -1e9, max_ee = -1e9, max_base = -1e9;
  r.drive(8.0, Eigen::Vector2d(0.3, 0.0), [&] {
    max_x_d = std::max(max_x_d, r.rig.server().lastTick().x_d.x());
    max_ee = std::max(max_ee, r.rig.eePosition().x());
    max_base = std::max(max_base, r.base().x());
  });
  r.drive(2.0, Eigen::Vector2d::Zero(), [&] {
    max_ee = std::max(max_ee, r.rig.eePosition().x());
    max_base = std::max(max_base, r.base().x());
  });
  std::printf(
      "driven at a wall at x %.2f m (margin %.2f): x_d up to %.4f m, the hand %.4f m, the base "
      "%.4f m; the station's target at %.2f m\n",
      kWallFront, kMargin, max_x_d, max_ee, max_base, r.x_d.x());
  EXPECT_GT(r.x_d.x(), kWallFront + 0.2);  // the operator's target went through
  EXPECT_LE(max_x_d, kWallFront - kMargin + 1e-9);
  EXPECT_LT(max_ee, kWallFront);
  EXPECT_GT(max_ee, kWallFront - kMargin - 0.05);  // it went up to the wall
  EXPECT_LT(max_base, kWallFront - 0.5);
  EXPECT_FALSE(r.follower().walking());
  EXPECT_GT(r.min_height, 0.8 * kNominalHeight);
}

TEST(TeleopLockstepWalkSafety, DrivenBackwardsAtAWallBehindNoFootGoesThroughIt) {
  // A wall 1.4 m behind the base (x in [-1.6, -1.4] m), reversed into at 0.3 m/s for 7 s: the
  // hand's target, ahead of the base, does not reach it; the base's reference brakes and stops
  // short of it by the footprint and the margin.
  constexpr double kWallBack = -1.4;
  DrivenRobot r([=](ServerSettings& s) {
    s.safety.obstacle_enabled = true;
    s.safety.obstacle_min_world = Eigen::Vector3d(kWallBack - 0.2, -3.0, 0.0);
    s.safety.obstacle_max_world = Eigen::Vector3d(kWallBack, 3.0, 2.0);
    s.safety.obstacle_margin_m = 0.05;
  });
  r.rig.run(0.5);
  const std::vector<std::string>& feet = r.rig.world().settings().foot_links;
  double min_foot = 1e9, min_base = 1e9;
  const auto look = [&] {
    for (const std::string& foot : feet) {
      min_foot = std::min(min_foot, r.rig.world().linkPose(foot).translation.x());
    }
    min_base = std::min(min_base, r.base().x());
  };
  r.drive(7.0, Eigen::Vector2d(-0.3, 0.0), look);
  r.drive(4.0, Eigen::Vector2d::Zero(), look);  // the base settles at the edge, then stands
  std::printf(
      "reversed at a wall at x %.2f m: the base down to %.4f m, the feet to %.4f m; the station's "
      "target at %.2f m\n",
      kWallBack, min_base, min_foot, r.x_d.x());
  EXPECT_LT(r.x_d.x() - kEe.x(), kWallBack - 0.2);  // the operator's base would be through it
  // No foot through the wall, the base's origin held off by its footprint (the farthest nominal
  // foot, 0.38 m, and the margin); it went up to it. Afterwards the target, left behind the base
  // as the station moved it, turns the robot around there (the feet sweep its footprint).
  EXPECT_GT(min_foot, kWallBack);
  EXPECT_GT(min_base, kWallBack + 0.4);
  EXPECT_LT(min_base, kWallBack + 0.5);
  EXPECT_GT(r.min_height, 0.8 * kNominalHeight);
}

TEST(TeleopLockstepWalkSafety, AWalkingMismatchIsSaidOnceSayingWhichEndWalks) {
  {
    // The robot walks, the station does not (its targets say walk_enabled false).
    test::LogCapture log;
    DrivenRobot r;
    r.rig.run(0.5, [&](double) {
      tether_TeleopTarget m = r.rig.target(kEe, Eigen::Vector3d::Zero());
      m.walk_enabled = false;
      r.rig.server().receiveTarget(m, r.rig.clock().now());
    });
    const std::vector<std::string> said = log.linesWith("walk:", spdlog::level::warn);
    ASSERT_EQ(said.size(), 1u);
    EXPECT_EQ(said[0],
              "robot_server: walk: this robot walks (walk.enabled) but the operator station does "
              "not: it holds x_d in its box about the base, so the robot does not walk after it");
    EXPECT_TRUE(r.rig.server().wrench().walk_enabled);
  }
  {
    // The station walks, the robot (the fixed-base arm) does not.
    test::LogCapture log;
    test::LockstepRig arm(test::serverSettingsFor(test::kArmUrdf));
    arm.run(0.3, [&](double) {
      tether_TeleopTarget m = arm.target(Eigen::Vector3d(0.5, 0.0, 0.4), Eigen::Vector3d::Zero());
      m.walk_enabled = true;  // the rig's target says false: its arm does not walk
      m.base_velocity_robot[0] = 0.2;
      arm.server().receiveTarget(m, arm.clock().now());
    });
    const std::vector<std::string> said = log.linesWith("walk:", spdlog::level::warn);
    ASSERT_EQ(said.size(), 1u);
    EXPECT_EQ(said[0],
              "robot_server: walk: the operator station walks (walk.enabled) but this robot does "
              "not: its target beyond safety.workspace_*_robot is clamped to the box, its base "
              "command ignored");
    EXPECT_FALSE(arm.server().wrench().walk_enabled);
  }
  {
    // Both walk: nothing said, the rig's own targets (a station set up as its robot) alike.
    test::LogCapture log;
    DrivenRobot r;
    r.rig.run(0.3, [&](double) { r.rig.send(kEe, Eigen::Vector3d::Zero()); });
    r.drive(0.3, Eigen::Vector2d::Zero());
    EXPECT_TRUE(log.linesWith("walk: this robot", spdlog::level::warn).empty());
    EXPECT_TRUE(log.linesWith("walk: the operator station", spdlog::level::warn).empty());
  }
}

}  // namespace
}  // namespace tether
