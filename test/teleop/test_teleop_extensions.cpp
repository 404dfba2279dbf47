// The paper's proposed extensions of the target augmentation (its discussion), each behind a flag:
// target acceleration (x_d, v_d, a_d) and the 6-DoF orientation target (theta_d, omega_d).
// SO(3) maps against independent constructions, the augmented dynamics and the new cost against
// central finite differences, K_aug against re-solves after steps of a_d and the orientation
// target, the solver rotating the end-effector, and the flags off reproducing the paper's problem.

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "common/rotations.hpp"
#include "robot_server/ocp/ddp_solver.hpp"
#include "robot_server/teleop/arm_model.hpp"
#include "robot_server/teleop/end_effector_costs.hpp"
#include "robot_server/teleop/legged_model.hpp"
#include "robot_server/teleop/teleop_policy.hpp"
#include "robot_server/teleop/teleop_settings.hpp"
#include "robot_server/wbc/policy_evaluation.hpp"
#include "test/teleop/policy_input.hpp"
#include "test/teleop/teleop_test_util.hpp"

namespace tether {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d randomVector(std::mt19937& rng, double magnitude) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d v(normal(rng), normal(rng), normal(rng));
  return magnitude * v.normalized();
}

double rotationAngle(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(R).angle();
}

// ---- SO(3) ----

TEST(So3, ExpMatchesAngleAxisAndLogInvertsIt) {
  std::mt19937 rng(1);
  for (double magnitude : {0.0, 1e-9, 1e-5, 3e-3, 0.99e-2, 1.01e-2, 0.3, 1.5, 3.0, 3.14}) {
    for (int trial = 0; trial < 4; ++trial) {
      const Eigen::Vector3d phi = randomVector(rng, magnitude);
      const Eigen::Matrix3d R = so3Exp(phi);
      const Eigen::Matrix3d R_eigen =
          magnitude == 0.0 ? Eigen::Matrix3d::Identity()
                           : Eigen::AngleAxisd(magnitude, phi.normalized()).toRotationMatrix();
      EXPECT_LT((R - R_eigen).cwiseAbs().maxCoeff(), 4e-15) << magnitude;
      EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 4e-15);
      EXPECT_LT((so3Log(R) - phi).norm(), 1e-13 * std::max(1.0, 1.0 / (kPi - magnitude)))
          << magnitude;
    }
  }
}

TEST(So3, LeftJacobianAndInverseMatchFiniteDifferences) {
  std::mt19937 rng(2);
  for (double magnitude : {0.0, 2e-3, 0.99e-2, 1.01e-2, 0.4, 1.7, 2.9}) {
    const Eigen::Vector3d phi = randomVector(rng, magnitude);
    // J_l: Exp(phi + d) Exp(phi)' = Exp(J_l d); columns by central differences of the Log.
    const double eps = 1e-6;
    Eigen::Matrix3d J_fd;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = eps * Eigen::Vector3d::Unit(k);
      const Eigen::Matrix3d R0t = so3Exp(phi).transpose();
      J_fd.col(k) = (so3Log(so3Exp(phi + d) * R0t) - so3Log(so3Exp(phi - d) * R0t)) / (2 * eps);
    }
    EXPECT_LT((so3LeftJacobian(phi) - J_fd).cwiseAbs().maxCoeff(), 1e-8) << magnitude;
    // J_l^-1: Log(Exp(e) Exp(phi)) = phi + J_l^-1 e.
    Eigen::Matrix3d Jinv_fd;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = eps * Eigen::Vector3d::Unit(k);
      Jinv_fd.col(k) =
          (so3Log(so3Exp(e) * so3Exp(phi)) - so3Log(so3Exp(-e) * so3Exp(phi))) / (2 * eps);
    }
    EXPECT_LT((so3LeftJacobianInverse(phi) - Jinv_fd).cwiseAbs().maxCoeff(), 1e-8) << magnitude;
    EXPECT_LT((so3LeftJacobianInverse(phi) * so3LeftJacobian(phi) - Eigen::Matrix3d::Identity())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-14)
        << magnitude;
  }
}

// ---- the augmented dynamics ----

TEST(TargetAugmentationExtensions, LayoutPlacesTheBlocksAfterTheirPredecessors) {
  const TargetAugmentation off{30, 3};
  EXPECT_EQ(off.stateDim(), 36);  // the paper's
  EXPECT_EQ(off.augmentedDim(), 6);
  const TargetAugmentation acc{30, 3, {true, false}};
  EXPECT_EQ(acc.stateDim(), 39);
  EXPECT_EQ(acc.adOffset(), 36);
  const TargetAugmentation rot{30, 3, {false, true}};
  EXPECT_EQ(rot.stateDim(), 42);
  EXPECT_EQ(rot.thetaOffset(), 36);
  EXPECT_EQ(rot.omegaOffset(), 39);
  const TargetAugmentation both{30, 3, {true, true}};
  EXPECT_EQ(both.stateDim(), 45);
  EXPECT_EQ(both.adOffset(), 36);
  EXPECT_EQ(both.thetaOffset(), 39);
  EXPECT_EQ(both.omegaOffset(), 42);
  std::vector<int> expected(15);
  for (int i = 0; i < 15; ++i) expected[static_cast<std::size_t>(i)] = 30 + i;
  EXPECT_EQ(both.indices(), expected);
}

TEST(TargetAugmentationExtensions, ADecayingAccelerationIsIntegratedExactlyAndLinearizedSo) {
  // da/dt = -a / tau: a(T) = a0 e^(-T/tau), v(T) = v0 + a0 tau (1 - e^(-T/tau)),
  // x(T) = x0 + v0 T + a0 tau (T - tau (1 - e^(-T/tau))).
  auto inner =
      std::make_shared<DiscretizedSystem>(std::make_shared<test::Nonlinear>(), Integrator::kRk4);
  TargetExtensions extensions{true, false};
  extensions.acceleration_decay_s = 0.1;
  const TargetAugmentedSystem system(inner, 3, TargetPrediction::kConstantVelocity, extensions);
  const TargetAugmentation& l = system.layout();
  const int n = system.stateDim();
  Vector x = Vector::Zero(n);
  const Eigen::Vector3d x_d(0.3, -0.2, 0.5), v_d(0.1, 0.4, -0.3), a_d(-1.0, 0.5, 2.0);
  x.segment<3>(l.xdOffset()) = x_d;
  x.segment<3>(l.vdOffset()) = v_d;
  x.segment<3>(l.adOffset()) = a_d;
  const Vector u = Vector::Zero(2);
  auto data = system.createData();
  const double dt = 0.02, tau = 0.1;
  Vector x_next(n);
  Matrix A(n, n), B(n, 2);
  system.linearize(0.0, dt, x, u, data.get(), x_next, A, B);
  // The target block is linear: its rows of A reproduce the step exactly.
  const Vector predicted = A.bottomRows(l.augmentedDim()) * x;
  EXPECT_LT((predicted - x_next.tail(l.augmentedDim())).cwiseAbs().maxCoeff(), 1e-15);
  for (int k = 0; k < 50; ++k) {
    system.step(0.0, dt, x, u, data.get(), x_next);
    x = x_next;
  }
  const double T = 1.0, e = std::exp(-T / tau);
  EXPECT_LT((x.segment<3>(l.adOffset()) - a_d * e).norm(), 1e-14);
  EXPECT_LT((x.segment<3>(l.vdOffset()) - (v_d + a_d * tau * (1 - e))).norm(), 1e-13);
  EXPECT_LT((x.segment<3>(l.xdOffset()) - (x_d + T * v_d + a_d * tau * (T - tau * (1 - e)))).norm(),
            1e-13);
}

TEST(TargetAugmentationExtensions, StepIntegratesEveryBlockExactly) {
  auto inner =
      std::make_shared<DiscretizedSystem>(std::make_shared<test::Nonlinear>(), Integrator::kRk4);
  const TargetAugmentedSystem system(inner, 3, TargetPrediction::kConstantVelocity, {true, true});
  const TargetAugmentation& l = system.layout();
  ASSERT_EQ(system.stateDim(), 17);
  Vector x = Vector::Zero(17);
  const Eigen::Vector3d x_d(0.3, -0.2, 0.5), v_d(0.1, 0.4, -0.3), a_d(-1.0, 0.5, 2.0);
  const Eigen::Vector3d theta0(0.2, -0.1, 2.5), omega(0.3, -0.2, 1.5);
  x.segment<3>(l.xdOffset()) = x_d;
  x.segment<3>(l.vdOffset()) = v_d;
  x.segment<3>(l.adOffset()) = a_d;
  x.segment<3>(l.thetaOffset()) = theta0;
  x.segment<3>(l.omegaOffset()) = omega;
  const Vector u = Vector::Zero(2);
  auto data = system.createData();
  const double dt = 0.02;
  const int steps = 50;
  Vector x_next(17);
  for (int k = 0; k < steps; ++k) {
    system.step(0.0, dt, x, u, data.get(), x_next);
    x = x_next;
  }
  const double T = dt * steps;
  EXPECT_LT((x.segment<3>(l.xdOffset()) - (x_d + T * v_d + 0.5 * T * T * a_d)).norm(), 1e-13);
  EXPECT_LT((x.segment<3>(l.vdOffset()) - (v_d + T * a_d)).norm(), 1e-13);
  EXPECT_EQ(Eigen::Vector3d(x.segment<3>(l.adOffset())), a_d);
  EXPECT_EQ(Eigen::Vector3d(x.segment<3>(l.omegaOffset())), omega);
  // dR_d/dt = [omega]x R_d with constant world omega: R_d(T) = Exp(omega T) R_d(0). The rotation
  // angle goes from 2.5 rad through pi to 2.25 rad: the chart wraps (the vector flips), the
  // rotation it stands for does not.
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(omega.norm() * T, omega.normalized()).toRotationMatrix() *
      Eigen::AngleAxisd(theta0.norm(), theta0.normalized()).toRotationMatrix();
  EXPECT_LT((so3Exp(x.segment<3>(l.thetaOffset())) - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(x.segment<3>(l.thetaOffset()).dot(theta0), 0.0);  // wrapped
}

TEST(TargetAugmentationExtensions, LinearizationMatchesFiniteDifferencesAtRandomStates) {
  auto inner =
      std::make_shared<DiscretizedSystem>(std::make_shared<test::Nonlinear>(), Integrator::kRk4);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (TargetPrediction prediction :
       {TargetPrediction::kConstantVelocity, TargetPrediction::kHold}) {
    for (TargetExtensions ext : {TargetExtensions{true, false}, TargetExtensions{false, true},
                                 TargetExtensions{true, true}}) {
      const TargetAugmentedSystem system(inner, 3, prediction, ext);
      const TargetAugmentation& l = system.layout();
      const int nx = system.stateDim();
      for (int trial = 0; trial < 4; ++trial) {
        Vector x(nx), u(2);
        for (int i = 0; i < nx; ++i) x(i) = uni(rng);
        u << uni(rng), uni(rng);
        if (ext.orientation) {
          // Small, moderate and large orientation targets, a fast angular velocity.
          x.segment<3>(l.thetaOffset()) = randomVector(rng, std::array{1e-3, 0.5, 2.0, 2.8}[trial]);
          x.segment<3>(l.omegaOffset()) = randomVector(rng, 3.0);
        }
        const double dt = 0.05;
        auto data = system.createData();
        Vector x_next(nx), x_step(nx);
        Matrix A = Matrix::Constant(nx, nx, 7.0), B = Matrix::Constant(nx, 2, 7.0);  // garbage
        system.linearize(0.0, dt, x, u, data.get(), x_next, A, B);
        system.step(0.0, dt, x, u, data.get(), x_step);
        EXPECT_EQ(x_next, x_step);
        Matrix AB(nx, nx + 2);
        AB << A, B;
        const Matrix fd = test::discreteJacobian(system, 0.0, dt, x, u);
        EXPECT_LT((AB - fd).cwiseAbs().maxCoeff(), 1e-8)
            << "acceleration " << ext.acceleration << " orientation " << ext.orientation
            << " trial " << trial;
        if (prediction == TargetPrediction::kConstantVelocity && ext.acceleration) {
          EXPECT_DOUBLE_EQ(A(l.xdOffset(), l.adOffset()), 0.5 * dt * dt);
          EXPECT_DOUBLE_EQ(A(l.vdOffset(), l.adOffset()), dt);
        }
      }
    }
  }
}

// ---- the arm with the extensions ----

TeleopOcp armOcp(ControllerMode mode, TargetExtensions ext) {
  ArmTaskSettings s;
  s.task.augment = ext;
  return buildArmOcp(test::armSetup(), s, mode);
}

using Target = TargetState;

Vector augmentedState(const TeleopOcp& ocp, ControllerMode mode, const Target& target) {
  TeleopPolicyEvaluator evaluator(mode, ocp.layout);
  Vector x(ocp.layout.stateDim());
  evaluator.observation(ocp.x_nominal, target, x);
  return x;
}

SolverSettings convergedSettings(int max_iterations = 100) {
  SolverSettings s;
  s.horizon = 1.0;
  s.num_nodes = 50;
  s.max_iterations = max_iterations;
  s.num_threads = 1;
  s.merit_tolerance = 1e-12;
  return s;
}

TEST(ArmTeleopExtensions, CostLinearizationsMatchFiniteDifferences) {
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {true, true});
  const OptimalControlProblem& problem = *ocp.problem;
  ASSERT_EQ(problem.stateDim(), 6 + 15);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  bool saw_target_cost = false;
  for (int trial = 0; trial < 6; ++trial) {
    Vector x(problem.stateDim());
    x.head(6) = ocp.x_nominal;
    x.segment<3>(ocp.layout.xdOffset()) = ocp.eePosition(ocp.x_nominal);
    x.segment(ocp.layout.vdOffset(), 6).setZero();
    x.segment<3>(ocp.layout.thetaOffset()) = randomVector(rng, 0.4 * trial);
    x.segment<3>(ocp.layout.omegaOffset()) = randomVector(rng, 1.0);
    for (int i = 0; i < 6; ++i) x(i) += uni(rng);
    Vector u(problem.inputDim());
    for (int i = 0; i < u.size(); ++i) u(i) = uni(rng);
    test::expectStageCostModelsMatchFiniteDifferences(problem, x, u);
    for (const StageCostTerm& c : problem.stageCosts()) {
      if (c.name == "ee_orientation") {
        QuadraticModel model(problem.stateDim(), problem.inputDim());
        c.term->addQuadraticApproximation(0.0, x, u, 1.0, *c.term->createData(), model);
        saw_target_cost = true;
        EXPECT_NE(dynamic_cast<const EndEffectorOrientationTargetCost*>(c.term.get()), nullptr);
        // The target's own gradient is there (a wrong cost would track the fixed orientation).
        EXPECT_GT(model.dx.segment<3>(ocp.layout.thetaOffset()).norm(), 1e-3) << trial;
      }
    }
  }
  EXPECT_TRUE(saw_target_cost);
}

TEST(ArmTeleopExtensions, OrientationTargetGaussNewtonHessianIsExactAtZeroResidual) {
  // At R_ee = R_d the residual vanishes, so the Gauss-Newton Hessian is the true Hessian, in the
  // joints, the target and across.
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {false, true});
  const StageCostTerm* term = nullptr;
  for (const StageCostTerm& c : ocp.problem->stageCosts()) {
    if (c.name == "ee_orientation") term = &c;
  }
  ASSERT_NE(term, nullptr);
  Vector q = ocp.x_nominal;
  q(1) += 0.3;
  q(3) -= 0.4;
  Target target{ocp.eePosition(q), Eigen::Vector3d::Zero(), {}};
  target.extras.theta_d = ocp.orientationTarget(ocp.eeRotation(q));
  ASSERT_GT(target.extras.theta_d.norm(), 0.1);
  Vector x = augmentedState(ocp, ControllerMode::kAugmented, target);
  x.head(6) = q;
  const Vector u = Vector::Zero(6);
  QuadraticModel model(ocp.problem->stateDim(), ocp.problem->inputDim());
  term->term->addQuadraticApproximation(0.0, x, u, 1.0, *term->term->createData(), model);
  EXPECT_NEAR(model.value, 0.0, 1e-20);
  std::vector<int> idx = {0, 1, 2, 3, 4, 5};
  for (int k = 0; k < 3; ++k) idx.push_back(ocp.layout.thetaOffset() + k);
  const double eps = 1e-4;
  for (int i : idx) {
    for (int j : idx) {
      auto at = [&](double di, double dj) {
        Vector xx = x;
        xx(i) += di;
        xx(j) += dj;
        return term->term->value(0.0, xx, u, *term->term->createData());
      };
      const double fd =
          (at(eps, eps) - at(eps, -eps) - at(-eps, eps) + at(-eps, -eps)) / (4 * eps * eps);
      EXPECT_NEAR(model.dxx(i, j), fd, 1e-5 * std::max(1.0, std::abs(fd))) << i << "," << j;
    }
  }
}

TEST(ArmTeleopExtensions, OrientationTargetCostAtZeroIsTheFixedOrientationCost) {
  const TeleopOcp off = armOcp(ControllerMode::kAugmented, {});
  const TeleopOcp on = armOcp(ControllerMode::kAugmented, {false, true});
  const FrameInState ee{on.model, on.ee_frame, 0};
  const EndEffectorOrientationCost fixed(ee, on.ee_rotation_ref, 5.0);
  const EndEffectorOrientationTargetCost target(ee, on.ee_rotation_ref, on.layout.thetaOffset(),
                                                5.0);
  EXPECT_LT((off.ee_rotation_ref - on.ee_rotation_ref).cwiseAbs().maxCoeff(), 1e-15);
  Vector x = Vector::Zero(on.layout.stateDim());
  x.head(6) = on.x_nominal + Vector::Constant(6, 0.2);
  const Vector u = Vector::Zero(6);
  QuadraticModel a(x.size(), 6), b(x.size(), 6);
  fixed.addQuadraticApproximation(0.0, x, u, 1.0, *fixed.createData(), a);
  target.addQuadraticApproximation(0.0, x, u, 1.0, *target.createData(), b);
  EXPECT_GT(a.value, 1e-3);
  EXPECT_NEAR(a.value, b.value, 1e-14);
  EXPECT_LT((a.dx.head(6) - b.dx.head(6)).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((a.dxx.topLeftCorner(6, 6) - b.dxx.topLeftCorner(6, 6)).cwiseAbs().maxCoeff(), 1e-13);
  // A rotated target: w/2 ||R_ref - Exp(theta) R_ref||_F^2 = 2 w (1 - cos |theta|).
  x.head(6) = on.x_nominal;
  x.segment<3>(on.layout.thetaOffset()) = Eigen::Vector3d(0.0, 0.0, 0.5);
  EXPECT_NEAR(target.value(0.0, x, u, *target.createData()), 2.0 * 5.0 * (1.0 - std::cos(0.5)),
              1e-12);
}

TEST(ArmTeleopExtensions, TheOperatorsOrientationSwitchSelectsTheOrientationWeight) {
  // s_o = 0 (no orientation sent): the task's weight w; s_o = 1: the target weight W, value,
  // gradient and Hessian alike; the layout carries s_o after omega_d.
  TargetExtensions extensions{false, true};
  extensions.orientation_target_weight = 300.0;
  const TeleopOcp on = armOcp(ControllerMode::kAugmented, extensions);
  ASSERT_TRUE(on.layout.hasOrientationEngaged());
  EXPECT_EQ(on.layout.augmentedDim(), 6 + 7);
  EXPECT_EQ(on.layout.orientationEngagedOffset(), on.layout.omegaOffset() + 3);
  const FrameInState ee{on.model, on.ee_frame, 0};
  const EndEffectorOrientationTargetCost plain(ee, on.ee_rotation_ref, on.layout.thetaOffset(),
                                               5.0);
  const EndEffectorOrientationTargetCost switched(ee, on.ee_rotation_ref, on.layout.thetaOffset(),
                                                  5.0, on.layout.orientationEngagedOffset(), 300.0);
  Vector x = Vector::Zero(on.layout.stateDim());
  x.head(6) = on.x_nominal + Vector::Constant(6, 0.2);
  x.segment<3>(on.layout.thetaOffset()) = Eigen::Vector3d(0.1, -0.2, 0.3);
  const Vector u = Vector::Zero(6);
  for (const double s_o : {0.0, 1.0}) {
    x(on.layout.orientationEngagedOffset()) = s_o;
    const double ratio = s_o == 0.0 ? 1.0 : 300.0 / 5.0;
    QuadraticModel a(x.size(), 6), b(x.size(), 6);
    plain.addQuadraticApproximation(0.0, x, u, 1.0, *plain.createData(), a);
    switched.addQuadraticApproximation(0.0, x, u, 1.0, *switched.createData(), b);
    EXPECT_GT(a.value, 1e-3);
    EXPECT_NEAR(b.value, ratio * a.value, 1e-12 * ratio);
    EXPECT_NEAR(switched.value(0.0, x, u, *switched.createData()), b.value, 1e-12 * ratio);
    EXPECT_LT((b.dx - ratio * a.dx).cwiseAbs().maxCoeff(), 1e-10 * ratio);
    EXPECT_LT((b.dxx - ratio * a.dxx).cwiseAbs().maxCoeff(), 1e-10 * ratio);
  }
}

TEST(ArmTeleopExtensions, TheOperatorsOrientationSwitchStiffensThePosition) {
  // s_o = 0: exactly the task's Q_ee,p (bit for bit: a position-only operator's problem is the
  // one without the switch); s_o = 1: ee_position_target_weight, value, gradient and Hessian as
  // a cost built with it; the problem builder wires the switch only when both weights are set.
  TargetExtensions extensions{false, true};
  extensions.orientation_target_weight = 300.0;
  const TeleopOcp on = armOcp(ControllerMode::kAugmented, extensions);
  const FrameInState ee{on.model, on.ee_frame, 0};
  const Eigen::Vector3d w(1000.0, 800.0, 1200.0), w_target(3000.0, 2500.0, 4000.0);
  const int engaged = on.layout.orientationEngagedOffset();
  const EndEffectorPositionCost plain(ee, on.layout.xdOffset(), w);
  const EndEffectorPositionCost stiff(ee, on.layout.xdOffset(), w_target);
  const EndEffectorPositionCost switched(ee, on.layout.xdOffset(), w, engaged, w_target);
  Vector x = Vector::Zero(on.layout.stateDim());
  x.head(6) = on.x_nominal + Vector::Constant(6, 0.2);
  x.segment<3>(on.layout.xdOffset()) = on.eePosition(on.x_nominal);
  const Vector u = Vector::Zero(6);
  for (const double s_o : {0.0, 1.0}) {
    x(engaged) = s_o;
    const EndEffectorPositionCost& expected = s_o == 0.0 ? plain : stiff;
    QuadraticModel a(x.size(), 6), b(x.size(), 6);
    expected.addQuadraticApproximation(0.0, x, u, 1.0, *expected.createData(), a);
    switched.addQuadraticApproximation(0.0, x, u, 1.0, *switched.createData(), b);
    EXPECT_GT(a.value, 1e-2);
    EXPECT_EQ(b.value, a.value) << s_o;
    EXPECT_EQ(switched.value(0.0, x, u, *switched.createData()),
              expected.value(0.0, x, u, *expected.createData()));
    EXPECT_EQ(b.dx, a.dx) << s_o;
    EXPECT_EQ(b.dxx, a.dxx) << s_o;
  }
  // Halfway, the weights halfway: the value is linear in Q.
  x(engaged) = 0.5;
  const double half = switched.value(0.0, x, u, *switched.createData());
  const double lo = plain.value(0.0, x, u, *plain.createData());
  const double hi = stiff.value(0.0, x, u, *stiff.createData());
  EXPECT_NEAR(half, 0.5 * (lo + hi), 1e-12 * hi);
  // The builder: with ee_position_target_weight the problem's "ee_position" follows s_o; without
  // it, or without s_o in the layout, it does not.
  auto positionValue = [&](const TeleopOcp& ocp, double s_o) {
    Vector xx = Vector::Zero(ocp.layout.stateDim());
    xx.head(6) = ocp.x_nominal + Vector::Constant(6, 0.2);
    xx.segment<3>(ocp.layout.xdOffset()) = ocp.eePosition(ocp.x_nominal);
    if (ocp.layout.hasOrientationEngaged()) xx(ocp.layout.orientationEngagedOffset()) = s_o;
    for (const StageCostTerm& c : ocp.problem->stageCosts()) {
      if (c.name == "ee_position") return c.term->value(0.0, xx, u, *c.term->createData());
    }
    ADD_FAILURE() << "no ee_position term";
    return 0.0;
  };
  ArmTaskSettings settings;
  settings.task.augment = extensions;
  settings.task.ee_position_target_weight = Eigen::Vector3d::Constant(3.0 * 200.0);
  const TeleopOcp wired = buildArmOcp(test::armSetup(), settings, ControllerMode::kAugmented);
  EXPECT_NEAR(positionValue(wired, 1.0), 3.0 * positionValue(wired, 0.0),
              1e-12 * positionValue(wired, 1.0));
  EXPECT_EQ(positionValue(wired, 0.0), positionValue(on, 0.0));
  EXPECT_EQ(positionValue(on, 1.0), positionValue(on, 0.0));
  settings.task.augment.orientation_target_weight = 0.0;  // no s_o: no switch
  const TeleopOcp unswitched = buildArmOcp(test::armSetup(), settings, ControllerMode::kAugmented);
  EXPECT_FALSE(unswitched.layout.hasOrientationEngaged());
  EXPECT_EQ(positionValue(unswitched, 1.0), positionValue(on, 0.0));
}

TEST(ArmTeleopExtensions, FlagsOffKeepThePaperProblemAndZeroExtrasGiveItsSolution) {
  const Target target{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.0, 0.05), {}};
  const TeleopOcp off = armOcp(ControllerMode::kAugmented, {});
  const TeleopOcp on = armOcp(ControllerMode::kAugmented, {true, true});
  EXPECT_EQ(off.layout.stateDim(), 12);
  EXPECT_EQ(off.layout.augmentedDim(), 6);
  EXPECT_EQ(off.problem->stateDim(), 12);
  EXPECT_FALSE(off.layout.extensions.any());
  ASSERT_EQ(off.problem->stageCosts().size(), on.problem->stageCosts().size());
  for (std::size_t i = 0; i < off.problem->stageCosts().size(); ++i) {
    EXPECT_EQ(off.problem->stageCosts()[i].name, on.problem->stageCosts()[i].name);
  }
  Target t = target;
  t.x_d = off.eePosition(off.x_nominal) + Eigen::Vector3d(0.05, 0.03, -0.02);
  DdpSolver a(off.problem, convergedSettings()), b(on.problem, convergedSettings());
  ASSERT_TRUE(
      a.solve(0.0, augmentedState(off, ControllerMode::kAugmented, t), off.coldStartInputs(50))
          .ok());
  ASSERT_TRUE(
      b.solve(0.0, augmentedState(on, ControllerMode::kAugmented, t), on.coldStartInputs(50)).ok());
  // Zero acceleration and the fixed orientation as the target: the same optimum and the same
  // feedback on (x_d, v_d).
  EXPECT_LT((a.inputs() - b.inputs()).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((a.states() - b.states().topRows(12)).cwiseAbs().maxCoeff(), 1e-8);
  FeedbackPolicy pa, pb;
  a.fillPolicy(pa);
  b.fillPolicy(pb);
  EXPECT_LT((pa.gain(0) - pb.gain(0).leftCols(12)).cwiseAbs().maxCoeff(),
            1e-6 * pa.gain(0).cwiseAbs().maxCoeff());
  // The settings default off.
  EXPECT_FALSE(TeleopSettings{}.arm.task.augment.any());
  EXPECT_FALSE(TeleopSettings{}.legged.task.augment.any());
}

TEST(ArmTeleopExtensions, AccelerationIsPredictedAndTrackedOverTheHorizon) {
  const Eigen::Vector3d v_d(0.05, 0.0, 0.0), a_d(0.0, 0.3, -0.2);
  double end_error[2] = {0.0, 0.0};
  for (int with = 0; with < 2; ++with) {
    const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {with == 1, false});
    Target t{ocp.eePosition(ocp.x_nominal), v_d, {}};
    t.extras.a_d = a_d;
    DdpSolver solver(ocp.problem, convergedSettings());
    ASSERT_TRUE(
        solver
            .solve(0.0, augmentedState(ocp, ControllerMode::kAugmented, t), ocp.coldStartInputs(50))
            .ok());
    const Eigen::VectorXd& times = solver.times();
    if (with == 1) {
      for (int i = 0; i <= 50; i += 5) {
        const double s = times(i);
        const Eigen::Vector3d expected = t.x_d + s * v_d + 0.5 * s * s * a_d;
        EXPECT_LT((solver.states().col(i).segment<3>(ocp.layout.xdOffset()) - expected).norm(),
                  1e-13)
            << i;
      }
    }
    // Against the accelerating target, T = 1 s: with a_d the arm follows the parabola; without
    // it the arm follows the straight line and misses by up to a_d T^2 / 2 = 0.18 m.
    const Eigen::Vector3d truth = t.x_d + v_d + 0.5 * a_d;
    end_error[with] = (ocp.eePosition(solver.states().col(50).head(6)) - truth).norm();
  }
  std::printf("end-of-horizon error to the accelerating target: %.4f m without a_d, %.4f m with\n",
              end_error[0], end_error[1]);
  EXPECT_GT(end_error[0], 0.1);
  EXPECT_LT(end_error[1], 0.35 * end_error[0]);
}

TEST(ArmTeleopExtensions, AnOrientationTargetRotatesTheEndEffector) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, -0.4).normalized();
  const double angle = 0.35;
  double error_end[2] = {0.0, 0.0};
  for (int with = 0; with < 2; ++with) {
    const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {false, with == 1});
    const Eigen::Matrix3d R_d =
        Eigen::AngleAxisd(angle, axis).toRotationMatrix() * ocp.eeRotation(ocp.x_nominal);
    Target t{ocp.eePosition(ocp.x_nominal), Eigen::Vector3d::Zero(), {}};
    t.extras = targetExtras(ocp.ee_rotation_ref, false, Eigen::Vector3d::Zero(), true,
                            Eigen::Quaterniond(R_d), Eigen::Vector3d::Zero());
    EXPECT_NEAR(t.extras.theta_d.norm(), angle, 1e-12);
    DdpSolver solver(ocp.problem, convergedSettings());
    ASSERT_TRUE(
        solver
            .solve(0.0, augmentedState(ocp, ControllerMode::kAugmented, t), ocp.coldStartInputs(50))
            .ok());
    const double before = rotationAngle(ocp.eeRotation(ocp.x_nominal) * R_d.transpose());
    EXPECT_NEAR(before, angle, 1e-9);
    error_end[with] =
        rotationAngle(ocp.eeRotation(solver.states().col(50).head(6)) * R_d.transpose());
  }
  std::printf(
      "orientation error after 1 s: %.4f rad with the fixed orientation, %.4f rad with "
      "the target (from %.2f rad)\n",
      error_end[0], error_end[1], angle);
  EXPECT_GT(error_end[0],
            0.8 * angle);  // the fixed orientation keeps the end-effector where it was
  EXPECT_LT(error_end[1], 0.4 * angle);
}

TEST(ArmTeleopExtensions, AnAngularVelocityTargetIsPredictedAsARotationAndFollowed) {
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {false, true});
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, 1.0, -0.4).normalized();
  const Eigen::Vector3d omega = 0.4 * axis;  // rad/s
  Target t{ocp.eePosition(ocp.x_nominal), Eigen::Vector3d::Zero(), {}};
  t.extras.omega_d = omega;
  DdpSolver solver(ocp.problem, convergedSettings());
  ASSERT_TRUE(
      solver.solve(0.0, augmentedState(ocp, ControllerMode::kAugmented, t), ocp.coldStartInputs(50))
          .ok());
  for (int i = 0; i <= 50; i += 10) {
    const Eigen::Matrix3d expected =
        Eigen::AngleAxisd(0.4 * solver.times()(i), axis).toRotationMatrix() * ocp.ee_rotation_ref;
    const Eigen::Matrix3d predicted =
        so3Exp(solver.states().col(i).segment<3>(ocp.layout.thetaOffset())) * ocp.ee_rotation_ref;
    EXPECT_LT((predicted - expected).cwiseAbs().maxCoeff(), 1e-13) << i;
  }
  // At the end of the horizon the end-effector has turned with the target (0.4 rad by then),
  // where the fixed orientation's optimum stays put.
  const TeleopOcp fixed = armOcp(ControllerMode::kAugmented, {});
  DdpSolver fixed_solver(fixed.problem, convergedSettings());
  ASSERT_TRUE(fixed_solver
                  .solve(0.0, augmentedState(fixed, ControllerMode::kAugmented, t),
                         fixed.coldStartInputs(50))
                  .ok());
  const Eigen::Matrix3d R_target_end =
      Eigen::AngleAxisd(0.4, axis).toRotationMatrix() * ocp.ee_rotation_ref;
  const double with =
      rotationAngle(ocp.eeRotation(solver.states().col(50).head(6)) * R_target_end.transpose());
  const double without = rotationAngle(fixed.eeRotation(fixed_solver.states().col(50).head(6)) *
                                       R_target_end.transpose());
  std::printf("turning target, error after 1 s: %.4f rad with omega_d, %.4f rad without\n", with,
              without);
  EXPECT_GT(without, 0.35);
  EXPECT_LT(with, 0.6 * without);
}

/// u_bar + K_aug (x_aug - x_bar_aug) against the re-solved optimum after a step of one extension
/// block (the paper's first-order claim for the new augmented states).
void expectKaugPredictsResolve(const TeleopOcp& ocp, const Target& nominal,
                               const std::function<void(Target&, double)>& step,
                               SolverSettings settings, const char* what, double max_ratio,
                               int compare_tail = -1) {
  DdpSolver solver(ocp.problem, settings);
  ASSERT_TRUE(solver
                  .solve(0.0, augmentedState(ocp, ControllerMode::kAugmented, nominal),
                         ocp.coldStartInputs(50))
                  .ok());
  FeedbackPolicy policy;
  solver.fillPolicy(policy);
  const Vector u_bar = policy.nominalInputs().col(0);
  TeleopPolicyEvaluator evaluator(ControllerMode::kAugmented, ocp.layout);
  const int nu = ocp.problem->inputDim();
  const int k = compare_tail < 0 ? nu : compare_tail;
  for (double eps : {4e-3, 1e-3}) {
    Target moved = nominal;
    step(moved, eps);
    Vector u_pred(nu);
    test::policyInput(evaluator, policy, 0.0, ocp.x_nominal, moved, u_pred);
    DdpSolver resolve(ocp.problem, settings);
    ASSERT_TRUE(
        resolve.solve(0.0, augmentedState(ocp, ControllerMode::kAugmented, moved), policy).ok());
    const Vector u_true = resolve.inputs().col(0);
    const double change = (u_true - u_bar).tail(k).norm();
    const double error = (u_pred - u_true).tail(k).norm();
    EXPECT_GT(change, 0.05 * eps) << what;
    // Without feedback the error would be the whole change (a wrong or missing gain column leaves
    // most of it).
    EXPECT_LT(error, max_ratio * change) << what << " eps " << eps;
    std::printf("K_aug, %s step %g: change of u_0 %.3g, error of the prediction %.3g (%.2f%%)\n",
                what, eps, change, error, 100.0 * error / change);
  }
}

Target armNominalTarget(const TeleopOcp& ocp) {
  Target t{ocp.eePosition(ocp.x_nominal) + Eigen::Vector3d(0.05, 0.03, -0.02),
           Eigen::Vector3d(0.1, 0.0, 0.05),
           {}};
  t.extras.a_d = Eigen::Vector3d(0.1, -0.2, 0.05);
  t.extras.theta_d = Eigen::Vector3d(0.1, -0.15, 0.2);
  t.extras.omega_d = Eigen::Vector3d(0.1, 0.2, -0.1);
  return t;
}

void stepAcceleration(Target& t, double eps) {
  t.extras.a_d += eps * Eigen::Vector3d(1.0, 0.5, 0.7);
}
void stepOrientation(Target& t, double eps) {
  // Rotate the target orientation R_d = Exp(theta_d) R_ref by eps about a world axis.
  t.extras.theta_d =
      so3Log(so3Exp(eps * Eigen::Vector3d(-0.6, 1.0, 0.4)) * so3Exp(t.extras.theta_d));
}
void stepAngularVelocity(Target& t, double eps) {
  t.extras.omega_d += eps * Eigen::Vector3d(0.5, 1.0, -0.8);
}

TEST(ArmTeleopExtensions, KaugPredictsTheReSolvedFirstInputAtRestToFirstOrder) {
  // The target where the end-effector is, at rest: every residual of the optimum is zero, so the
  // Gauss-Newton Hessians are exact and so are the gains: the prediction error is second order.
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {true, true});
  const Target rest{ocp.eePosition(ocp.x_nominal), Eigen::Vector3d::Zero(), {}};
  expectKaugPredictsResolve(ocp, rest, stepAcceleration, convergedSettings(), "a_d at rest", 0.01);
  expectKaugPredictsResolve(ocp, rest, stepOrientation, convergedSettings(), "theta_d at rest",
                            0.01);
  expectKaugPredictsResolve(ocp, rest, stepAngularVelocity, convergedSettings(), "omega_d at rest",
                            0.01);
}

TEST(ArmTeleopExtensions, KaugPredictsTheReSolvedFirstInputOnAMovingTarget) {
  // A target that moves, accelerates and turns: the residuals along the horizon make the
  // Gauss-Newton gains those of a slightly different problem (as for x_d, v_d in
  // test_teleop_arm): 18-30 % of the change remain, the same fraction at both step sizes (a gain
  // error, first order, not a nonlinearity). A missing gain column leaves 100 %, a wrong sign 200
  // %.
  const TeleopOcp ocp = armOcp(ControllerMode::kAugmented, {true, true});
  const Target moving = armNominalTarget(ocp);
  expectKaugPredictsResolve(ocp, moving, stepOrientation, convergedSettings(), "theta_d moving",
                            0.4);
  expectKaugPredictsResolve(ocp, moving, stepAngularVelocity, convergedSettings(), "omega_d moving",
                            0.4);
  expectKaugPredictsResolve(ocp, moving, stepAcceleration, convergedSettings(), "a_d moving", 0.4);
}

TEST(ArmTeleopExtensions, BaselineHoldsEveryExtensionAndTheEvaluatorFillsTheBlocks) {
  const TeleopOcp ocp = armOcp(ControllerMode::kBaseline, {true, true});
  const Target t = armNominalTarget(ocp);
  const Vector x_base = augmentedState(ocp, ControllerMode::kBaseline, t);
  const TargetAugmentation& l = ocp.layout;
  EXPECT_EQ(x_base.segment<3>(l.vdOffset()).norm(), 0.0);
  EXPECT_EQ(x_base.segment<3>(l.adOffset()).norm(), 0.0);
  EXPECT_EQ(x_base.segment<3>(l.omegaOffset()).norm(), 0.0);
  EXPECT_EQ(Eigen::Vector3d(x_base.segment<3>(l.thetaOffset())), t.extras.theta_d);
  const Vector x_aug = augmentedState(ocp, ControllerMode::kAugmented, t);
  EXPECT_EQ(Eigen::Vector3d(x_aug.segment<3>(l.xdOffset())), t.x_d);
  EXPECT_EQ(Eigen::Vector3d(x_aug.segment<3>(l.vdOffset())), t.v_d);
  EXPECT_EQ(Eigen::Vector3d(x_aug.segment<3>(l.adOffset())), t.extras.a_d);
  EXPECT_EQ(Eigen::Vector3d(x_aug.segment<3>(l.thetaOffset())), t.extras.theta_d);
  EXPECT_EQ(Eigen::Vector3d(x_aug.segment<3>(l.omegaOffset())), t.extras.omega_d);
  DdpSolver solver(ocp.problem, convergedSettings());
  ASSERT_TRUE(solver.solve(0.0, x_base, ocp.coldStartInputs(50)).ok());
  // Held: the predicted target blocks are constant over the horizon.
  for (int i = 0; i <= 50; ++i) {
    EXPECT_EQ(solver.states().col(i).tail(l.augmentedDim()), x_base.tail(l.augmentedDim())) << i;
  }
  // Augmented: evaluate() = the policy's own feedback on the augmented indices only.
  const TeleopOcp aug = armOcp(ControllerMode::kAugmented, {true, true});
  DdpSolver s2(aug.problem, convergedSettings());
  ASSERT_TRUE(s2.solve(0.0, x_aug, aug.coldStartInputs(50)).ok());
  FeedbackPolicy policy;
  s2.fillPolicy(policy);
  const double t_eval = 0.113;
  Vector x_bar(l.stateDim());
  policy.nominalState(t_eval, x_bar);
  Target moved = t;
  moved.extras.a_d += Eigen::Vector3d(0.3, 0.0, 0.0);
  moved.extras.theta_d += Eigen::Vector3d(0.0, 0.05, 0.0);
  moved.extras.omega_d += Eigen::Vector3d(0.0, 0.0, 0.2);
  Vector x_expected = x_bar;
  x_expected.segment<3>(l.xdOffset()) = moved.x_d;
  x_expected.segment<3>(l.vdOffset()) = moved.v_d;
  x_expected.segment<3>(l.adOffset()) = moved.extras.a_d;
  x_expected.segment<3>(l.thetaOffset()) = moved.extras.theta_d;
  x_expected.segment<3>(l.omegaOffset()) = moved.extras.omega_d;
  Vector expected(6), u(6), u_bar(6);
  policy.evaluate(t_eval, x_expected, expected);
  policy.nominalInput(t_eval, u_bar);
  TeleopPolicyEvaluator evaluator(ControllerMode::kAugmented, aug.layout);
  test::policyInput(evaluator, policy, t_eval, aug.x_nominal + Vector::Constant(6, 0.01), moved, u);
  EXPECT_LT((u - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT((u - u_bar).norm(), 1e-3);
}

TEST(ArmTeleopExtensions, TargetExtrasFromAnOperatorSample) {
  const Eigen::Matrix3d R_ref =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d rot(0.2, -0.4, 0.1);
  const Eigen::Quaterniond q(so3Exp(rot) * R_ref);
  const Eigen::Vector3d a(1.0, 2.0, 3.0), w(0.1, 0.2, 0.3);
  const TargetExtras on = targetExtras(R_ref, true, a, true, q, w);
  EXPECT_LT((on.theta_d - rot).norm(), 1e-14);
  EXPECT_EQ(on.a_d, a);
  EXPECT_EQ(on.omega_d, w);
  const TargetExtras off = targetExtras(R_ref, false, a, false, q, w);
  EXPECT_EQ(off.a_d.norm() + off.theta_d.norm() + off.omega_d.norm(), 0.0);
  // A non-unit wire quaternion within the validator's tolerance is normalized.
  const Eigen::Quaterniond q_long(1.001 * q.w(), 1.001 * q.x(), 1.001 * q.y(), 1.001 * q.z());
  EXPECT_LT((targetExtras(R_ref, false, a, true, q_long, w).theta_d - rot).norm(), 1e-12);
}

TEST(TeleopSettingsExtensions, FlagsReadFromMpcForBothRobotsOrientationOnByDefault) {
  auto read = [](const std::string& text) {
    const ConfigFile file = ConfigFile::fromString(text, "robot.yaml");
    TeleopSettings s = readTeleopSettings(file.root());
    file.finish();
    return s;
  };
  const std::string base = "mpc: {mode: augmented, horizon: 1.0, node_spacing: 0.02";
  // The orientation block is on unless turned off (an operator without a wrist sends none and
  // keeps the fixed orientation); the acceleration is off unless turned on.
  const TeleopSettings defaults = read(base + "}");
  EXPECT_TRUE(defaults.arm.task.augment.orientation && defaults.legged.task.augment.orientation);
  EXPECT_FALSE(defaults.arm.task.augment.acceleration || defaults.legged.task.augment.acceleration);
  EXPECT_EQ(defaults.legged.task.augment.acceleration_decay_s, 0.1);
  EXPECT_EQ(defaults.legged.task.augment.orientation_target_weight, 0.0);
  const TeleopSettings off = read(base + ", augment_orientation: false}");
  EXPECT_FALSE(off.arm.task.augment.any());
  EXPECT_FALSE(off.legged.task.augment.any());
  const TeleopSettings acc =
      read(base + ", augment_acceleration: true, augment_orientation: false, " +
           "acceleration_decay_s: 0.2}");
  EXPECT_TRUE(acc.arm.task.augment.acceleration && acc.legged.task.augment.acceleration);
  EXPECT_FALSE(acc.arm.task.augment.orientation || acc.legged.task.augment.orientation);
  EXPECT_EQ(acc.arm.task.augment.acceleration_decay_s, 0.2);
  const TeleopSettings rot =
      read(base + "}\nlegged_manipulator: {ee_orientation_target_weight: 300}");
  EXPECT_TRUE(rot.arm.task.augment.orientation && rot.legged.task.augment.orientation);
  EXPECT_FALSE(rot.arm.task.augment.acceleration);
  EXPECT_EQ(rot.legged.task.augment.orientation_target_weight, 300.0);
  EXPECT_EQ(rot.arm.task.augment.orientation_target_weight, 0.0);
  EXPECT_EQ(rot.legged.task.ee_position_target_weight, Eigen::Vector3d::Zero());
  const TeleopSettings stiff =
      read(base + "}\nlegged_manipulator: {ee_position_target_weight: [3000, 2000, 1000]}");
  EXPECT_EQ(stiff.legged.task.ee_position_target_weight, Eigen::Vector3d(3000, 2000, 1000));
  EXPECT_EQ(stiff.arm.task.ee_position_target_weight, Eigen::Vector3d::Zero());
  std::string negative;
  try {
    read(base + "}\narm: {ee_position_target_weight: [3000, -1, 1000]}");
  } catch (const std::exception& e) {
    negative = e.what();
  }
  EXPECT_NE(negative.find("arm.ee_position_target_weight"), std::string::npos) << negative;
  std::string partial;  // a zero axis would drop that axis's position cost while turning
  try {
    read(base + "}\nlegged_manipulator: {ee_position_target_weight: [3000, 3000, 0]}");
  } catch (const std::exception& e) {
    partial = e.what();
  }
  EXPECT_NE(partial.find("legged_manipulator.ee_position_target_weight must be all zero (as "
                         "ee_position_weight) or all > 0"),
            std::string::npos)
      << partial;
  std::string error;
  try {
    read(base + ", augment_orientation: sideways}");
  } catch (const std::exception& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("mpc.augment_orientation"), std::string::npos) << error;
}

// ---- the legged manipulator with the extensions ----

const LeggedOcp& leggedOcp() {
  static const LeggedOcp ocp = [] {
    LeggedTaskSettings s;
    s.task.augment = {true, true};
    return buildLeggedOcp(test::quadrupedSetup(), s, ControllerMode::kAugmented);
  }();
  return ocp;
}

TEST(LeggedTeleopExtensions, DynamicsAndCostLinearizationsMatchFiniteDifferences) {
  const TeleopOcp& ocp = leggedOcp().ocp;
  const OptimalControlProblem& problem = *ocp.problem;
  ASSERT_EQ(problem.stateDim(), 30 + 15);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(-0.1, 0.1);
  for (int trial = 0; trial < 3; ++trial) {
    Target t{ocp.eePosition(ocp.x_nominal), Eigen::Vector3d(0.1, 0, 0), {}};
    t.extras.a_d = randomVector(rng, 0.5);
    t.extras.theta_d = randomVector(rng, 0.3 + 0.5 * trial);
    t.extras.omega_d = randomVector(rng, 0.8);
    Vector x = augmentedState(ocp, ControllerMode::kAugmented, t);
    for (int i = 0; i < 30; ++i) x(i) += uni(rng);
    Vector u = ocp.u_nominal;
    for (int i = 0; i < u.size(); ++i) u(i) += uni(rng);
    for (const StageCostTerm& c : problem.stageCosts()) {
      if (c.name != "ee_orientation" && c.name != "ee_position") continue;
      QuadraticModel model(problem.stateDim(), problem.inputDim());
      c.term->addQuadraticApproximation(0.0, x, u, 1.0, *c.term->createData(), model);
      Vector grad(problem.stateDim() + problem.inputDim());
      grad << model.dx, model.du;
      const Vector fd = test::costGradient(*c.term, 0.0, x, u);
      EXPECT_LT((grad - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.norm())) << c.name;
    }
    // The augmented block of the dynamics (the centroidal block has its own tests).
    const DiscreteSystem& system = problem.dynamics();
    const int nx = problem.stateDim();
    const double dt = 0.02;
    auto data = system.createData();
    Vector x_next(nx);
    Matrix A(nx, nx), B(nx, problem.inputDim());
    system.linearize(0.0, dt, x, u, data.get(), x_next, A, B);
    const Matrix fd = test::discreteJacobian(system, 0.0, dt, x, u);
    EXPECT_LT((A.bottomRows(15) - fd.bottomRows(15).leftCols(nx)).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_EQ(B.bottomRows(15).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT(fd.bottomRows(15).rightCols(problem.inputDim()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(LeggedTeleopExtensions, KaugPredictsTheReSolvedArmInputAfterAnOrientationStep) {
  const TeleopOcp& ocp = leggedOcp().ocp;
  const Target nominal{ocp.eePosition(ocp.x_nominal), Eigen::Vector3d::Zero(), {}};
  SolverSettings s = convergedSettings(60);
  s.num_threads = 2;
  const auto start = std::chrono::steady_clock::now();
  // At rest (zero residuals, exact Gauss-Newton gains); the arm's joint velocities (the last 18
  // inputs) react, the forces barely change.
  expectKaugPredictsResolve(ocp, nominal, stepOrientation, s, "legged theta_d at rest", 0.02, 18);
  std::printf("legged K_aug check (3 converged solves, both flags, 2 threads): %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace
}  // namespace tether
