// The walk plan: the base reference against its closed form, the footholds against Raibert's
// heuristic computed by hand, the swing paths' ends and rates, the trot window's start and stop,
// the walk terms' derivatives against central finite differences, the base follower's goal, speed
// and acceleration limits, its turn in place and its stop on a cycle boundary, and the settings.

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/config.hpp"
#include "robot_server/teleop/base_follower.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/walk_terms.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

LeggedTaskSettings leggedSettings() {
  LeggedTaskSettings s;
  s.gait.period = 0.7;
  s.gait.duty = 0.65;
  s.gait.swing_height = 0.05;
  return s;
}

WalkSettings walkOn() {
  WalkSettings w;
  w.enabled = true;
  return w;
}

const LeggedOcp& walkingOcp() {
  static const LeggedOcp ocp = buildLeggedOcp(test::quadrupedSetup(), leggedSettings(),
                                              ControllerMode::kAugmented, walkOn());
  return ocp;
}

const WalkModel& walkModel() {
  return walkingOcp().walk->model();
}

TEST(WalkPlan, TheBaseReferenceMovesOnAtItsRateAndStopsAtTheGoal) {
  WalkPlan plan;
  plan.t = 1.0;
  plan.base.pose << 0.1, -0.2, 0.3;
  plan.base.rate << 0.3, 0.4, -0.2;               // 0.5 m/s
  plan.goal << 0.1 + 0.6, -0.2 + 0.8, 0.3 - 0.1;  // 1 m along the rate, 0.1 rad
  const BasePose2 early = baseReference(plan, 1.4);
  EXPECT_NEAR(early.pose.x(), 0.1 + 0.3 * 0.4, 1e-12);
  EXPECT_NEAR(early.pose.y(), -0.2 + 0.4 * 0.4, 1e-12);
  EXPECT_NEAR(early.pose.z(), 0.3 - 0.2 * 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(early.rate.x(), 0.3);
  const BasePose2 turned = baseReference(plan, 1.6);  // the 0.1 rad took 0.5 s
  EXPECT_NEAR(turned.pose.z(), 0.2, 1e-12);
  EXPECT_EQ(turned.rate.z(), 0.0);
  const BasePose2 late = baseReference(plan, 3.5);  // the metre took 2 s
  EXPECT_NEAR((late.pose - plan.goal).norm(), 0.0, 1e-12);
  EXPECT_EQ(late.rate.norm(), 0.0);
  EXPECT_EQ((baseReference(plan, 0.5).pose - plan.base.pose).norm(), 0.0);  // not before t
}

TEST(WalkPlan, AFootholdIsRaibertsWithCapturePointFeedback) {
  const WalkModel& m = walkModel();
  ASSERT_EQ(m.num_feet, 4);
  EXPECT_NEAR(m.foot_offset[0].x(), 0.35, 0.01);  // LF ahead of the base, left
  EXPECT_GT(m.foot_offset[0].y(), 0.1);
  EXPECT_GT(m.com_height, 0.3);
  WalkPlan plan;
  plan.t = 2.0;
  plan.trot = GaitWindow{1.0};
  plan.base.pose << 0.5, 0.0, 0.0;
  plan.base.rate << 0.3, 0.0, 0.0;
  plan.goal << 3.0, 0.0, 0.0;
  plan.base_measured << 0.45, 0.02, 0.0;  // the base 5 cm behind its reference, 2 cm left
  plan.base_velocity << 0.35, 0.05;
  for (int k = 0; k < 4; ++k) plan.foot_start[k] = Eigen::Vector3d(0.0, 0.0, 0.02);
  const double t_td = 2.2;
  const Eigen::Vector3d f = foothold(m, plan, 0, t_td);
  // The measured base moved on by the reference's 0.3 m/s for 0.2 s; half a stance (0.65 * 0.7 s)
  // at 0.3 m/s ahead; k (v - v_ref) sqrt(h / g) of feedback.
  const double root = std::sqrt(m.com_height / m.gravity);
  const double stance = 0.65 * 0.7;
  const Eigen::Vector2d expected = Eigen::Vector2d(0.45 + 0.06, 0.02) + m.foot_offset[0] +
                                   Eigen::Vector2d(0.5 * stance * 0.3, 0.0) +
                                   m.settings.capture_gain * Eigen::Vector2d(0.05, 0.05) * root;
  EXPECT_NEAR((f.head<2>() - expected).norm(), 0.0, 1e-12);
  EXPECT_EQ(f.z(), 0.02);
  // Turned: the offset turns with the base.
  plan.base.pose.z() = plan.base_measured.z() = M_PI / 2;
  plan.goal.z() = M_PI / 2;
  const Eigen::Vector3d turned = foothold(m, plan, 0, t_td);
  const Eigen::Vector2d rotated(-m.foot_offset[0].y(), m.foot_offset[0].x());
  EXPECT_NEAR((turned.head<2>() - (expected - m.foot_offset[0] + rotated)).norm(), 0.0, 1e-12);
  // A step beyond reach is clamped to max_step from the nominal position.
  plan.base_velocity << 3.0, 0.0;
  const Eigen::Vector3d far = foothold(m, plan, 0, t_td);
  const Eigen::Vector2d nominal = Eigen::Vector2d(0.45 + 0.06, 0.02) + rotated;
  EXPECT_NEAR((far.head<2>() - nominal).norm(), m.settings.max_step, 1e-12);
}

TEST(WalkPlan, SwingPathsRunFromLiftOffToTheFootholdAndChainStepToStep) {
  const WalkModel& m = walkModel();
  const GaitSchedule& gait = *m.gait;
  WalkPlan plan;
  plan.t = 1.0;
  plan.trot = GaitWindow{1.2};
  plan.base.rate << 0.3, 0.0, 0.0;
  plan.goal << 2.0, 0.0, 0.0;
  for (int k = 0; k < 4; ++k) {
    plan.foot_start[k] = Eigen::Vector3d(m.foot_offset[k].x(), m.foot_offset[k].y(), 0.02);
  }
  const double T = gait.trotSwingDuration(), period = 0.7;
  ASSERT_NEAR(T, 0.35 * 0.7, 1e-12);
  // LF (group 0) swings in [1.2, 1.2 + T), then again a period later.
  EXPECT_TRUE(inContact(m, plan, 0, 1.19));
  EXPECT_FALSE(inContact(m, plan, 0, 1.21));
  const double eps = 1e-7;
  const SwingFootReference start = swingPath(m, plan, 0, 1.2 + eps);
  EXPECT_LT((start.position - plan.foot_start[0]).norm(), 1e-5);
  const SwingFootReference end = swingPath(m, plan, 0, 1.2 + T - eps);
  const Eigen::Vector3d first = foothold(m, plan, 0, 1.2 + T);
  EXPECT_LT((end.position - first).norm(), 1e-5);
  EXPECT_GT(first.x(), plan.foot_start[0].x() + 0.1);  // a step forward
  const SwingFootReference second = swingPath(m, plan, 0, 1.2 + period + eps);
  EXPECT_LT((second.position - first).norm(), 1e-5);  // lifts off where the first landed
  // The rate is the path's derivative; apex at mid-swing.
  const double t = 1.2 + 0.3 * T, h = 1e-6;
  const Eigen::Vector3d fd =
      (swingPath(m, plan, 0, t + h).position - swingPath(m, plan, 0, t - h).position) / (2 * h);
  EXPECT_LT((swingPath(m, plan, 0, t).velocity - fd).norm(), 1e-6);
  const SwingFootReference apex = swingPath(m, plan, 0, 1.2 + 0.5 * T);
  EXPECT_NEAR(apex.position.z(), 0.02 + 0.05, 1e-9);
}

TEST(WalkPlan, TheTrotWindowStartsAndStopsTheGait) {
  const GaitSchedule& gait = *walkModel().gait;
  const GaitWindow window{1.0, 1.0 + 2 * 0.7};
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(gait.footPhase(k, 0.99, window).contact);
    EXPECT_TRUE(gait.footPhase(k, 2.4, window).contact);  // from the stop on
    EXPECT_TRUE(gait.footPhase(k, 5.0, window).contact);
  }
  // Inside: the settings' trot with its start at the window's.
  GaitSettings shifted = leggedSettings().gait;
  shifted.type = GaitType::kTrot;
  shifted.start_time = 1.0;
  const GaitSchedule reference(shifted, {0, 1, 1, 0});
  int swings = 0;
  for (double t = 1.0; t < 2.4; t += 0.0137) {
    for (int k = 0; k < 4; ++k) {
      const FootPhase a = gait.footPhase(k, t, window), b = reference.footPhase(k, t);
      EXPECT_EQ(a.contact, b.contact) << t;
      EXPECT_NEAR(a.swing_phase, b.swing_phase, 1e-12);
      swings += a.contact ? 0 : 1;
    }
  }
  EXPECT_GT(swings, 50);
  const SwingTimes times = gait.swingTimes(0, 1.1, window);
  EXPECT_NEAR(times.liftoff, 1.0, 1e-12);
  EXPECT_NEAR(times.touchdown, 1.0 + 0.245, 1e-12);
}

TEST(WalkTerms, BaseTrackingAndSwingPathsMatchFiniteDifferences) {
  const LeggedOcp& l = walkingOcp();
  const OptimalControlProblem& problem = *l.ocp.problem;
  WalkPlan plan;
  plan.t = 0.0;
  plan.trot = GaitWindow{0.0};
  plan.base.pose << 0.05, -0.02, 0.1;
  plan.base.rate << 0.3, 0.1, 0.2;
  plan.goal << 1.0, 0.3, 0.5;
  plan.base_measured << 0.02, 0.0, 0.05;
  plan.base_velocity << 0.2, 0.0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d xy = walkModel().foot_offset[k];
    plan.foot_start[k] = Eigen::Vector3d(xy.x(), xy.y(), 0.02);
  }
  l.walk->publish(plan);
  problem.preSolve();  // the MPC takes the plan
  ASSERT_EQ(l.walk->solvePlan().goal, plan.goal);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const int nx = l.ocp.layout.stateDim();
  Vector x = Vector::Zero(nx);
  x.head(30) = l.ocp.x_nominal;
  for (int i = 0; i < 6; ++i) x(i) += 5.0 * uni(rng);
  for (int i = 6; i < 30; ++i) x(i) += 0.1 * uni(rng);
  Vector u = l.ocp.u_nominal;
  for (int i = 12; i < 30; ++i) u(i) += 0.5 * uni(rng);
  test::expectStageCostModelsMatchFiniteDifferences(problem, x, u);
  const double t = 0.1;  // LF and RH swing
  int checked = 0;
  for (const EqualityTerm& eq : problem.equalities()) {
    if (eq.name.find("swing_path") == std::string::npos) continue;
    EXPECT_EQ(eq.activity.isActive(t), !inContact(walkModel(), plan, checked, t)) << eq.name;
    const Matrix J = test::analyticConstraintJacobian(*eq.term, t, x, u);
    const Matrix fd = test::constraintJacobian(*eq.term, t, x, u);
    EXPECT_GT(fd.cwiseAbs().maxCoeff(), 0.1) << eq.name;
    EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << eq.name;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  // The base cost's value by hand.
  for (const StageCostTerm& c : problem.stageCosts()) {
    if (c.name != "base_tracking") continue;
    const BasePose2 ref = baseReference(plan, t);
    const WalkSettings& w = walkModel().settings;
    const double m = l.info.mass;
    const double expected =
        0.5 * (w.base_position_weight * (x.segment<2>(6) - ref.pose.head<2>()).squaredNorm() +
               w.base_yaw_weight * std::pow(x(9) - ref.pose.z(), 2) +
               w.base_velocity_weight * (x.head<2>() / m - ref.rate.head<2>()).squaredNorm());
    EXPECT_NEAR(c.term->value(t, x, u, *c.term->createData()), expected, 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

/// The follower on a base that follows its reference exactly.
struct FollowerRun {
  std::shared_ptr<WalkPlanBoard> board = walkingOcp().walk;
  BaseFollower follower{board, 0.0025};
  BaseMeasurement base;
  Eigen::Matrix3Xd feet = Eigen::Matrix3Xd::Zero(3, 4);
  double t = 1.0;
  double max_speed = 0.0, max_acceleration = 0.0;
  Eigen::Vector2d last_rate = Eigen::Vector2d::Zero();

  void run(double seconds, const Eigen::Vector3d& x_d) {
    for (const double end = t + seconds; t < end; t += 0.0025) {
      const WalkPlan& p = follower.update(t, base, feet, x_d, Eigen::Vector3d::Zero());
      base.pose = p.base.pose;
      const Eigen::Vector2d rate = p.base.rate.head<2>();
      max_speed = std::max(max_speed, rate.norm());
      // (Arriving, the last few mm/s stop at once.)
      if (rate.norm() > 0.0) {
        max_acceleration = std::max(max_acceleration, (rate - last_rate).norm() / 0.0025);
      }
      last_rate = rate;
    }
  }
};

TEST(BaseFollower, ATargetOutOfReachWalksTheBaseThereWithinItsLimitsAndStandsAgain) {
  FollowerRun r;
  const WalkModel& m = walkModel();
  const Eigen::Vector3d x_d(1.5 + m.ee_offset.x(), 0.0, 0.9);
  r.run(0.0025, x_d);
  EXPECT_TRUE(r.follower.walking());
  const WalkPlan first = r.follower.plan();
  EXPECT_NEAR(first.trot.start, 1.0 + m.settings.lead_time, 1e-12);
  EXPECT_NEAR((first.goal - Eigen::Vector3d(1.5, 0.0, 0.0)).norm(), 0.0, 1e-12);
  r.run(12.0, x_d);
  EXPECT_FALSE(r.follower.walking());
  EXPECT_NEAR((r.base.pose - Eigen::Vector3d(1.5, 0.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.max_speed, m.settings.speed, 1e-9);  // it cruised at the limit
  EXPECT_LT(r.max_acceleration, m.settings.acceleration * (1.0 + 1e-9));
  EXPECT_EQ(r.follower.walksStarted(), 1u);
  // A target within the comfortable reach moves nothing.
  r.run(2.0, x_d + Eigen::Vector3d(0.1, 0.05, 0.0));
  EXPECT_FALSE(r.follower.walking());
}

TEST(BaseFollower, TheTrotStopsOnACycleBoundary) {
  FollowerRun r;
  const Eigen::Vector3d x_d(0.4 + walkModel().ee_offset.x(), 0.0, 0.9);
  double stop = kInf;
  const double start = 1.0 + walkModel().settings.lead_time;
  r.run(0.0025, x_d);
  for (int i = 0; i < 4000 && r.follower.walking(); ++i) {
    r.run(0.0025, x_d);
    stop = std::min(stop, r.follower.plan().trot.stop);
  }
  EXPECT_FALSE(r.follower.walking());
  ASSERT_LT(stop, kInf);
  const double cycles = (stop - start) / 0.7;
  EXPECT_NEAR(cycles, std::round(cycles), 1e-9);
}

TEST(BaseFollower, ATargetBehindTurnsTheBaseInPlaceFirst) {
  FollowerRun r;
  const Eigen::Vector3d x_d(-1.2, 0.0, 0.9);
  double turned_before_moving = 0.0;
  for (int i = 0; i < 4000; ++i) {
    r.run(0.0025, x_d);
    if (r.base.pose.head<2>().norm() < 1e-12) turned_before_moving = std::abs(r.base.pose.z());
  }
  EXPECT_NEAR(std::abs(r.follower.plan().goal.z()), M_PI, 1e-9);
  EXPECT_GT(turned_before_moving, M_PI - walkModel().settings.turn_in_place - 0.01);
  // Facing it, the arm's nominal reach on the target.
  const Eigen::Vector2d ee =
      r.base.pose.head<2>() +
      Eigen::Rotation2Dd(r.base.pose.z()).toRotationMatrix() * walkModel().ee_offset;
  EXPECT_NEAR((ee - x_d.head<2>()).norm(), 0.0, 1e-6);
}

TEST(WalkSettings, ReadFromTheWalkSectionWithValidation) {
  const ConfigFile ok = ConfigFile::fromString(
      "walk: {enabled: true, speed: 0.25, max_step: 0.12, capture_gain: 0.4}\n", "robot.yaml");
  const WalkSettings w = readWalkSettings(ok.root().childOr("walk"));
  ok.finish();
  EXPECT_TRUE(w.enabled);
  EXPECT_DOUBLE_EQ(w.speed, 0.25);
  EXPECT_DOUBLE_EQ(w.max_step, 0.12);
  EXPECT_DOUBLE_EQ(w.capture_gain, 0.4);
  auto error = [](const std::string& walk) {
    try {
      const ConfigFile f = ConfigFile::fromString(walk, "robot.yaml");
      readWalkSettings(f.root().childOr("walk"));
      f.finish();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("walk: {speed: 2}\n").find("walk.speed"), std::string::npos);
  EXPECT_NE(error("walk: {speeed: 0.2}\n").find("speeed"), std::string::npos);
  EXPECT_NE(error("walk: {arrive_distance: 0.1}\n").find("walk.arrive_distance"),
            std::string::npos);
  EXPECT_FALSE(WalkSettings{}.enabled);  // off unless asked for
}

}  // namespace
}  // namespace tether
