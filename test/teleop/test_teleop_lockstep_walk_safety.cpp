// Walking safely, end to end in lockstep on the in-process simulator with the deployed settings and
// walk.enabled: the operator's base command walks the robot; the workspace box goes with the base;
// an e-stop mid-walk lands the swing feet and stands before the safe stop; a lost link mid-walk
// stops the gait and holds. Every figure is the simulator's ground truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "test/server/server_test_util.hpp"

namespace tether {
namespace {

/// The nominal end effector (the hold's x_d of an unmoved robot).
const Eigen::Vector3d kEe(0.766, 0.0, 0.981);
constexpr double kNominalHeight = 0.55;  // m, the quadruped's standing base height

/// The quadruped walking on the simulator, an operator station driving it.
struct DrivenRobot {
  ServerSettings settings = [] {
    ServerSettings s = test::serverSettingsFor(test::kQuadrupedUrdf);
    s.walk.enabled = true;
    return s;
  }();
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
    tether_TeleopTarget m = rig.target(x, v);
    m.walk_enabled = true;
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
  // 0.3 m/s ahead for 5 s. The reference moves at the command from the trot's start (0.15 s on),
  // waiting while the base lags it by more than walk.max_lag; the base follows within that.
  r.drive(5.0, Eigen::Vector2d(0.3, 0.0));
  EXPECT_TRUE(r.follower().walking());
  EXPECT_TRUE(r.follower().commanded());
  const double walked = r.base().x() - start.x();
  const double reference = r.follower().plan().base.pose.x() - start.x();
  std::printf(
      "driven 5 s at 0.3 m/s: the reference went %.3f m (%.3f m without waiting), the base %.3f m, "
      "y %.4f m\n",
      reference, 0.3 * (5.0 - 0.15) - 0.045, walked, r.base().y() - start.y());
  EXPECT_LE(reference, 0.3 * (5.0 - 0.15) - 0.045 + 1e-6);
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

}  // namespace
}  // namespace tether
