// The legged manipulator's gait: the trot schedule's contact pattern and swing phases at known
// times, the swing height profile's derivatives against finite differences, the swing terms'
// linearizations against central finite differences, the gait settings, and a trot solve from the
// nominal pose: swing feet carry no force and rise to the swing height, stance feet stay put.

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "common/deploy_files.hpp"
#include "robot_server/ocp/ddp_solver.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_settings.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

// The shipped quadruped's feet in force-block order and its gait groups (LF + RH, RF + LH).
constexpr int kLF = 0, kLH = 1, kRF = 2, kRH = 3;
const std::vector<int> kDiagonals = {0, 1, 1, 0};

GaitSettings trot(double period, double duty, double start_time) {
  GaitSettings g;
  g.type = GaitType::kTrot;
  g.period = period;
  g.duty = duty;
  g.swing_height = 0.08;
  g.start_time = start_time;
  return g;
}

TEST(GaitSchedule, StandingKeepsEveryFootInContact) {
  const GaitSchedule standing;
  for (double t : {-1.0, 0.0, 0.3, 0.61, 17.25}) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_TRUE(standing.inContact(i, t));
      EXPECT_EQ(standing.swingVelocityReference(i, t), 0.0);
    }
  }
  EXPECT_EQ(LeggedTaskSettings{}.gait.type, GaitType::kStanding);
}

TEST(GaitSchedule, TrotAlternatesTheDiagonalPairsWithKnownPhases) {
  const GaitSchedule gait(trot(0.6, 0.5, 0.1), kDiagonals);
  // Before the start: standing.
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(gait.inContact(i, 0.05));
  // First half cycle: LF + RH swing, RF + LH stand; s = (t - 0.1) / 0.3.
  FootPhase p = gait.footPhase(kLF, 0.25);
  EXPECT_FALSE(p.contact);
  EXPECT_NEAR(p.swing_phase, 0.5, 1e-12);
  EXPECT_NEAR(gait.footPhase(kRH, 0.16).swing_phase, 0.2, 1e-12);
  EXPECT_TRUE(gait.inContact(kRF, 0.25));
  EXPECT_TRUE(gait.inContact(kLH, 0.25));
  // At the half cycle (a decimal boundary): the pairs switch, RF + LH lift off at s = 0.
  EXPECT_TRUE(gait.inContact(kLF, 0.4));
  EXPECT_TRUE(gait.inContact(kRH, 0.4));
  p = gait.footPhase(kRF, 0.4);
  EXPECT_FALSE(p.contact);
  EXPECT_NEAR(p.swing_phase, 0.0, 1e-9);
  EXPECT_NEAR(gait.footPhase(kLH, 0.55).swing_phase, 0.5, 1e-12);
  // Next cycle: LF + RH swing again.
  EXPECT_NEAR(gait.footPhase(kLF, 0.73).swing_phase, 0.1, 1e-12);
  EXPECT_TRUE(gait.inContact(kLH, 0.73));
  // Diagonal pairs share their state, exactly two feet stand at every time (duty 0.5).
  for (double t = 0.1; t < 3.0; t += 0.0137) {
    std::array<bool, 4> c{};
    for (int i = 0; i < 4; ++i) c[i] = gait.inContact(i, t);
    EXPECT_EQ(c[kLF], c[kRH]) << t;
    EXPECT_EQ(c[kRF], c[kLH]) << t;
    EXPECT_NE(c[kLF], c[kRF]) << t;
  }
  // Duty 0.75, period 0.8: each foot swings 0.2 s, with four-foot stance between the pairs.
  const GaitSchedule slow(trot(0.8, 0.75, 0.0), kDiagonals);
  EXPECT_DOUBLE_EQ(slow.swingDuration(), 0.2);
  EXPECT_NEAR(slow.footPhase(kLF, 0.05).swing_phase, 0.25, 1e-12);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(slow.inContact(i, 0.3)) << i;
  EXPECT_NEAR(slow.footPhase(kLH, 0.55).swing_phase, 0.75, 1e-12);
  EXPECT_TRUE(slow.inContact(kLF, 0.55));
}

TEST(GaitSchedule, SwingProfileAndItsRateMatchFiniteDifferences) {
  const double h = 0.08;
  EXPECT_EQ(swingHeight(h, 0.0), 0.0);
  EXPECT_EQ(swingHeight(h, 1.0), 0.0);
  EXPECT_NEAR(swingHeight(h, 0.5), h, 1e-15);
  EXPECT_NEAR(swingHeightRate(h, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(swingHeightRate(h, 1.0), 0.0, 1e-15);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.01, 0.99);
  const double e = 1e-6;
  for (int k = 0; k < 20; ++k) {
    const double s = uni(rng);
    const double fd = (swingHeight(h, s + e) - swingHeight(h, s - e)) / (2.0 * e);
    EXPECT_NEAR(swingHeightRate(h, s), fd, 1e-8) << s;
  }
  // In time: v_z,ref(t) = d z_ref / dt through the schedule (swing of 0.3 s).
  const GaitSchedule gait(trot(0.6, 0.5, 0.1), kDiagonals);
  for (double t : {0.13, 0.2, 0.31, 0.47, 0.66}) {
    for (int i = 0; i < 4; ++i) {
      if (gait.inContact(i, t)) continue;
      const double fd =
          (gait.swingHeightReference(i, t + e) - gait.swingHeightReference(i, t - e)) / (2.0 * e);
      EXPECT_NEAR(gait.swingVelocityReference(i, t), fd, 1e-7) << "t " << t << " foot " << i;
      EXPECT_GT(std::abs(fd), 0.01);  // not at the apex: a nonzero rate is compared
    }
  }
}

TEST(GaitSettings, ReadFromTheLeggedManipulatorSectionWithValidation) {
  const std::string mpc = "mpc: {mode: augmented, horizon: 1.0, node_spacing: 0.02}\n";
  const ConfigFile ok = ConfigFile::fromString(
      mpc +
          "legged_manipulator: {gait: trot, gait_period: 0.7, gait_duty: 0.6, swing_height: 0.05, "
          "gait_start_time: 2.0, swing_position_gain: 5}\n",
      "robot.yaml");
  const GaitSettings g = readTeleopSettings(ok.root()).legged.gait;
  ok.finish();
  EXPECT_EQ(g.type, GaitType::kTrot);
  EXPECT_DOUBLE_EQ(g.period, 0.7);
  EXPECT_DOUBLE_EQ(g.duty, 0.6);
  EXPECT_DOUBLE_EQ(g.swing_height, 0.05);
  EXPECT_DOUBLE_EQ(g.start_time, 2.0);
  EXPECT_DOUBLE_EQ(g.swing_position_gain, 5.0);
  auto error = [&](const std::string& legged) {
    try {
      readTeleopSettings(ConfigFile::fromString(mpc + legged, "robot.yaml").root());
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("legged_manipulator: {gait: gallop}\n").find("legged_manipulator.gait"),
            std::string::npos);
  EXPECT_NE(error("legged_manipulator: {gait_duty: 0.4}\n").find("legged_manipulator.gait_duty"),
            std::string::npos);
  EXPECT_NE(error("legged_manipulator: {gait_period: 0}\n").find("gait_period"), std::string::npos);
  EXPECT_NE(error("legged_manipulator: {swing_height: -0.1}\n").find("swing_height"),
            std::string::npos);
  EXPECT_NE(error("legged_manipulator: {swing_position_gain: -1}\n").find("swing_position_gain"),
            std::string::npos);
  // The deployed configuration stands.
  const ConfigFile deployed = ConfigFile::load(projectFile("deploy/robot.yaml"));
  EXPECT_EQ(readTeleopSettings(deployed.root()).legged.gait.type, GaitType::kStanding);
}

const GaitSettings kTestTrot = trot(0.6, 0.5, 0.1);

const LeggedOcp& trotOcp() {
  static const LeggedOcp ocp = [] {
    LeggedTaskSettings s;
    s.gait = kTestTrot;
    s.task.ee_position_weight.setConstant(1000.0);  // as deploy/robot.yaml
    return buildLeggedOcp(test::quadrupedSetup(), s, ControllerMode::kAugmented);
  }();
  return ocp;
}

TEST(LeggedGait, StandingAddsNoSwingTermsAndTrotSwitchesRowsByContact) {
  const LeggedOcp standing =
      buildLeggedOcp(test::quadrupedSetup(), LeggedTaskSettings{}, ControllerMode::kAugmented);
  EXPECT_EQ(standing.ocp.problem->equalities().size(), 4u);
  EXPECT_EQ(standing.ocp.problem->projectedRows(), 12);
  EXPECT_EQ(standing.gait().settings().type, GaitType::kStanding);
  const OptimalControlProblem& problem = *trotOcp().ocp.problem;
  auto activeRows = [&](double t) {
    int rows = 0;
    for (const EqualityTerm& eq : problem.equalities()) {
      if (eq.activity.isActive(t)) rows += eq.term->dim();
    }
    return rows;
  };
  auto activeCones = [&](double t) {
    int n = 0;
    for (const InequalityTerm& in : problem.inequalities()) {
      if (in.activity.isActive(t) && in.name.find("friction_cone") != std::string::npos) ++n;
    }
    return n;
  };
  EXPECT_EQ(activeRows(0.05), 12);  // standing before the start
  EXPECT_EQ(activeCones(0.05), 4);
  EXPECT_EQ(activeRows(0.2), 2 * 3 + 2 * 6);  // two stance feet, two swing feet (3 + 3 rows)
  EXPECT_EQ(activeCones(0.2), 2);
}

TEST(LeggedGait, SwingTermLinearizationsMatchFiniteDifferences) {
  const LeggedOcp& l = trotOcp();
  const OptimalControlProblem& problem = *l.ocp.problem;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 3; ++trial) {
    Vector x = Vector::Zero(l.ocp.layout.stateDim());
    x.head(30) = l.ocp.x_nominal;
    for (int i = 0; i < 6; ++i) x(i) += 5.0 * uni(rng);
    for (int i = 6; i < 30; ++i) x(i) += 0.2 * uni(rng);
    for (int i = 30; i < 36; ++i) x(i) = 0.3 * uni(rng);
    Vector u = l.ocp.u_nominal;
    for (int i = 0; i < 12; ++i) u(i) += 20.0 * uni(rng);
    for (int i = 12; i < 30; ++i) u(i) += 0.5 * uni(rng);
    const double t = 0.17 + 0.3 * trial;  // a swing time of one pair (the reference is nonzero)
    for (const EqualityTerm& eq : problem.equalities()) {
      if (eq.name.find("swing") == std::string::npos) continue;
      const Matrix J = test::analyticConstraintJacobian(*eq.term, t, x, u);
      const Matrix fd = test::constraintJacobian(*eq.term, t, x, u);
      EXPECT_GT(fd.cwiseAbs().maxCoeff(), 0.1) << eq.name;
      EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << eq.name << " trial " << trial;
      ++checked;
    }
    // The value: the foot's z velocity minus the profile's rate.
    CentroidalModelCache cache(l.info);
    cache.update(x, u, false);
    for (int i = 0; i < 4; ++i) {
      const double ground = 0.01, gain = 20.0;
      const SwingFootVelocityConstraint c(l.info, i, l.gait_schedule, ground, gain);
      Vector g(3);
      c.value(t, x, u, *c.createData(), g);
      const double z_ref = ground + l.gait().swingHeightReference(i, t);
      EXPECT_EQ(g(0), cache.footVelocity(i).x());  // stepping in place
      EXPECT_EQ(g(1), cache.footVelocity(i).y());
      EXPECT_NEAR(g(2),
                  cache.footVelocity(i).z() - l.gait().swingVelocityReference(i, t) -
                      gain * (z_ref - cache.footPosition(i).z()),
                  1e-12);
      // With the height feedback (off in the default settings), the position term's Jacobian.
      const Matrix J = test::analyticConstraintJacobian(c, t, x, u);
      const Matrix fd = test::constraintJacobian(c, t, x, u);
      EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
          << "foot " << i << " with gain";
      const SwingFootForceConstraint f(30, i);
      Vector gf(3);
      f.value(t, x, u, *f.createData(), gf);
      EXPECT_EQ((gf - u.segment<3>(3 * i)).norm(), 0.0);
    }
  }
  EXPECT_EQ(checked, 3 * 8);
}

TEST(LeggedGait, TrotPlanLiftsSwingFeetWithoutForceAndKeepsStanceFeetStill) {
  const LeggedOcp& l = trotOcp();
  const TeleopOcp& ocp = l.ocp;
  const RobotModel& model = ocp.model->model();
  const Eigen::Vector3d x_d = ocp.eePosition(ocp.x_nominal);
  Vector x0(ocp.layout.stateDim());
  x0 << ocp.x_nominal, x_d, Eigen::Vector3d::Zero();
  SolverSettings settings;
  settings.horizon = 1.0;
  settings.num_nodes = 50;
  settings.max_iterations = 30;
  settings.num_threads = 2;
  settings.merit_tolerance = 1e-10;
  DdpSolver solver(ocp.problem, settings);
  const SolverResult& result = solver.solve(0.0, x0, ocp.coldStartInputs(50));
  ASSERT_TRUE(result.policy_valid) << result.message;
  const double weight = -l.info.mass * model.gravity_world.z();
  const double mu = test::quadrupedSetup().profile().friction;
  const GaitSchedule& gait = l.gait();

  KinematicsCache kin(model);
  auto feet = [&](int n) {
    kin.update(solver.states().col(n).segment(6, model.nq));
    Eigen::Matrix<double, 3, 4> p;
    for (int i = 0; i < 4; ++i) p.col(i) = kin.placement(l.info.foot_frames[i]).translation;
    return p;
  };
  Eigen::Matrix<double, 3, 4> anchor = feet(0);  // where each foot last stood
  Eigen::Vector4d apex = Eigen::Vector4d::Constant(-1.0);
  double fz_sum = 0.0, max_horizontal = 0.0, max_touchdown = 0.0;
  int swing_nodes = 0;
  for (int n = 0; n < solver.numNodes(); ++n) {
    const double t = solver.times()(n);
    const auto un = solver.inputs().col(n);
    const Eigen::Matrix<double, 3, 4> p_next = feet(n + 1);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d f = un.segment<3>(3 * i);
      if (gait.inContact(i, t)) {
        fz_sum += f.z();
        EXPECT_LE(std::hypot(f.x(), f.y()), mu * f.z()) << "node " << n << " foot " << i;
        // Stance over [t_n, t_n+1]: the foot stays where it stood.
        EXPECT_LT((p_next.col(i) - anchor.col(i)).norm(), 1e-3) << "node " << n << " foot " << i;
      } else {
        ++swing_nodes;
        EXPECT_LT(f.norm(), 1e-3) << "node " << n << " foot " << i;
        apex(i) = std::max(apex(i), p_next(2, i) - anchor(2, i));
        // Stepping in place: the swing foot stays over where it lifted off.
        max_horizontal = std::max(max_horizontal, (p_next.col(i) - anchor.col(i)).head<2>().norm());
        // Touch-down (next node in stance): back on the ground, the new anchor.
        if (gait.inContact(i, solver.times()(n + 1))) {
          max_touchdown = std::max(max_touchdown, std::abs(p_next(2, i) - anchor(2, i)));
          anchor.col(i) = p_next.col(i);
        }
      }
    }
  }
  EXPECT_EQ(swing_nodes, 2 * 45);  // 45 nodes of trot (from t = 0.1 s), two feet swinging at each
  const double mean_fz = fz_sum / solver.numNodes();
  EXPECT_NEAR(mean_fz, weight, 0.005 * weight);  // the vertical momentum ends near where it began
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(apex(i), kTestTrot.swing_height, 0.01) << "foot " << i;
  }
  std::printf("trot plan: apex %.4f %.4f %.4f %.4f m, swing drift %.4f m, touch-down %.4f m\n",
              apex(0), apex(1), apex(2), apex(3), max_horizontal, max_touchdown);
  EXPECT_LT(max_horizontal, 0.01);
  EXPECT_LT(max_touchdown, 0.005);
  // The end-effector keeps to its static target while the base rocks over the diagonal supports
  // under it (2.4 cm at most here, against 3 mm standing).
  double max_ee = 0.0;
  for (int n = 0; n <= solver.numNodes(); ++n) {
    max_ee = std::max(max_ee, (ocp.eePosition(solver.states().col(n).head(30)) - x_d).norm());
  }
  std::printf("trot plan: end-effector within %.4f m of its static target\n", max_ee);
  EXPECT_LT(max_ee, 0.03);
}

}  // namespace
}  // namespace tether
