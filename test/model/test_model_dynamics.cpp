// Mass matrix, inverse dynamics, nonlinear effects and external wrenches against independent
// references: the mass matrix's own properties, finite differences of the potential and of
// M(q), a closed-form double pendulum, and conservation laws in free fall.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "test/model/model_test_util.hpp"

namespace tether {
namespace {

class DynamicsTest : public ::testing::TestWithParam<BaseType> {
 protected:
  const RobotModel model_ = RobotModel::fromUrdf(test::quadrupedUrdf(), GetParam());
};

TEST_P(DynamicsTest, MassMatrixIsSymmetricPositiveDefinite) {
  RobotData data(model_);
  std::mt19937 rng(23);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::MatrixXd M = crba(model_, data, test::randomConfiguration(model_, rng));
    EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
    const double min_eigenvalue =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues().minCoeff();
    EXPECT_GT(min_eigenvalue, 1e-6);
  }
}

TEST_P(DynamicsTest, MassMatrixGivesTheKineticEnergyOfTheLinks) {
  // 1/2 v^T M v against the sum over bodies of 1/2 m |c_dot|^2 + 1/2 w^T I w, with the body
  // velocities from central differences of the forward kinematics.
  RobotData data(model_), plus(model_), minus(model_);
  std::mt19937 rng(29);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::VectorXd v = test::randomVector(model_.nv, 1.0, rng);
    const double energy = 0.5 * v.dot(crba(model_, data, q) * v);
    forwardKinematics(model_, plus, Eigen::VectorXd(q + h * v));
    forwardKinematics(model_, minus, Eigen::VectorXd(q - h * v));
    double expected = 0.0;
    for (int i = 0; i < model_.numBodies(); ++i) {
      const BodyInertia& body = model_.inertia[i];
      const Eigen::Vector3d c_dot = (plus.body_placement[i].transformPoint(body.com) -
                                     minus.body_placement[i].transformPoint(body.com)) /
                                    (2.0 * h);
      const Eigen::Matrix3d& R = data.body_placement[i].rotation;
      const Eigen::Vector3d omega = test::angularRate(plus.body_placement[i].rotation,
                                                      minus.body_placement[i].rotation, R, h);
      expected += 0.5 * body.mass * c_dot.squaredNorm() +
                  0.5 * omega.dot(R * body.inertia_com * R.transpose() * omega);
    }
    EXPECT_NEAR(energy, expected, 1e-7 * (1.0 + expected));
  }
}

TEST_P(DynamicsTest, RneaEqualsMassMatrixTimesAccelerationPlusBias) {
  RobotData data(model_);
  std::mt19937 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::VectorXd v = test::randomVector(model_.nv, 2.0, rng);
    const Eigen::VectorXd a = test::randomVector(model_.nv, 5.0, rng);
    const Eigen::VectorXd tau = rnea(model_, data, q, v, a);
    const Eigen::MatrixXd M = crba(model_, data, q);
    const Eigen::VectorXd h = nonLinearEffects(model_, data, q, v);
    EXPECT_LT((tau - (M * a + h)).norm(), 1e-9 * (1.0 + tau.norm()));
  }
}

TEST_P(DynamicsTest, GravityIsTheGradientOfThePotentialEnergy) {
  RobotData data(model_);
  std::mt19937 rng(37);
  const double step = 1e-6;
  auto potential = [&](const Eigen::VectorXd& q) {
    const Eigen::Vector3d com = centerOfMass(model_, data, q);
    return -data.total_mass * model_.gravity_world.dot(com);
  };
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::VectorXd g = nonLinearEffects(model_, data, q, Eigen::VectorXd::Zero(model_.nv));
    EXPECT_LT((g - computeGeneralizedGravity(model_, data, q)).norm(), 1e-12);
    for (int j = 0; j < model_.nv; ++j) {
      Eigen::VectorXd q_plus = q, q_minus = q;
      q_plus(j) += step;
      q_minus(j) -= step;
      EXPECT_NEAR(g(j), (potential(q_plus) - potential(q_minus)) / (2.0 * step), 1e-6)
          << "dof " << j;
    }
  }
}

TEST_P(DynamicsTest, VelocityTermsFollowFromTheMassMatrix) {
  // C(q, v) v = dM/dt v - 1/2 d/dq (v^T M v): Lagrange's equations with M from CRBA only.
  RobotData data(model_);
  std::mt19937 rng(41);
  const double step = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::VectorXd v = test::randomVector(model_.nv, 1.5, rng);
    const Eigen::VectorXd h = nonLinearEffects(model_, data, q, v);  // copies out of data.tau
    const Eigen::VectorXd coriolis = h - computeGeneralizedGravity(model_, data, q);
    // crba returns a reference into data: copy each result before the next call.
    const Eigen::MatrixXd M_plus = crba(model_, data, Eigen::VectorXd(q + step * v));
    const Eigen::MatrixXd M_minus = crba(model_, data, Eigen::VectorXd(q - step * v));
    const Eigen::MatrixXd M_dot = (M_plus - M_minus) / (2.0 * step);
    Eigen::VectorXd energy_gradient(model_.nv);
    for (int j = 0; j < model_.nv; ++j) {
      Eigen::VectorXd q_plus = q, q_minus = q;
      q_plus(j) += step;
      q_minus(j) -= step;
      const double energy_plus = 0.5 * v.dot(crba(model_, data, q_plus) * v);
      const double energy_minus = 0.5 * v.dot(crba(model_, data, q_minus) * v);
      energy_gradient(j) = (energy_plus - energy_minus) / (2.0 * step);
    }
    const Eigen::VectorXd expected = M_dot * v - energy_gradient;
    EXPECT_LT((coriolis - expected).norm(), 1e-6 * (1.0 + expected.norm()));
  }
}

TEST_P(DynamicsTest, ExternalWrenchesEnterThroughTheFrameJacobians) {
  RobotData data(model_);
  std::mt19937 rng(43);
  const std::vector<int> frames = {model_.frameIndex("ee"), model_.frameIndex("LF_FOOT"),
                                   model_.frameIndex("RH_SHANK")};
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::VectorXd v = test::randomVector(model_.nv, 1.0, rng);
    const Eigen::VectorXd a = test::randomVector(model_.nv, 1.0, rng);
    std::vector<FrameWrench> wrenches;
    for (const int k : frames) {
      wrenches.push_back(FrameWrench{k, test::randomVector(6, 50.0, rng)});
    }
    const Eigen::VectorXd tau = rnea(model_, data, q, v, a, std::span<const FrameWrench>(wrenches));
    const Eigen::VectorXd tau_free = rnea(model_, data, q, v, a);
    computeFrameJacobians(model_, data, q);
    Eigen::VectorXd expected = tau_free;
    for (const FrameWrench& w : wrenches) {
      expected -= data.frame_jacobian[w.frame].transpose() * w.wrench_world;
    }
    EXPECT_LT((tau - expected).norm(), 1e-9 * (1.0 + tau.norm()));
  }
}

INSTANTIATE_TEST_SUITE_P(Bases, DynamicsTest,
                         ::testing::Values(BaseType::kFixed, BaseType::kFloating),
                         [](const auto& info) {
                           return info.param == BaseType::kFixed ? "fixed" : "floating";
                         });

TEST(DoublePendulum, MatchesTheClosedFormMassMatrixAndBiasForces) {
  const RobotModel model =
      RobotModel::fromUrdf(test::testData("double_pendulum.urdf"), BaseType::kFixed);
  ASSERT_EQ(model.nq, 2);
  ASSERT_EQ(model.joint_names, (std::vector<std::string>{"shoulder", "elbow"}));
  const double m1 = 2.0, l1 = 0.5, c1 = 0.25, I1 = 0.04;
  const double m2 = 1.0, c2 = 0.2, I2 = 0.015, g = 9.81;
  RobotData data(model);
  std::mt19937 rng(47);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d q = test::randomVector(2, 3.0, rng);
    const Eigen::Vector2d v = test::randomVector(2, 4.0, rng);
    const double cos2 = std::cos(q(1)), sin2 = std::sin(q(1));
    Eigen::Matrix2d M_expected;
    M_expected(0, 0) = I1 + I2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * cos2);
    M_expected(0, 1) = M_expected(1, 0) = I2 + m2 * (c2 * c2 + l1 * c2 * cos2);
    M_expected(1, 1) = I2 + m2 * c2 * c2;
    const double k = m2 * l1 * c2 * sin2;
    const Eigen::Vector2d gravity(
        (m1 * c1 + m2 * l1) * g * std::sin(q(0)) + m2 * c2 * g * std::sin(q(0) + q(1)),
        m2 * c2 * g * std::sin(q(0) + q(1)));
    const Eigen::Vector2d h_expected =
        Eigen::Vector2d(-k * (2 * v(0) * v(1) + v(1) * v(1)), k * v(0) * v(0)) + gravity;
    EXPECT_LT((crba(model, data, q) - M_expected).norm(), 1e-12);
    EXPECT_LT((nonLinearEffects(model, data, q, v) - h_expected).norm(), 1e-11);
    EXPECT_LT((computeGeneralizedGravity(model, data, q) - gravity).norm(), 1e-12);
  }
}

/// d/dt (q, v) = (v, M^-1 (-h)) of the passive robot.
struct PassiveDynamics {
  const RobotModel& model;
  RobotData& data;
  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const {
    const int n = model.nv;
    const Eigen::VectorXd q = x.head(n), v = x.tail(n);
    Eigen::VectorXd dx(2 * n);
    dx.head(n) = v;
    const Eigen::MatrixXd M = crba(model, data, q);
    dx.tail(n) = M.llt().solve(-nonLinearEffects(model, data, q, v));
    return dx;
  }
};

TEST(FreeFall, PassiveFloatingQuadrupedConservesEnergyAndMomentum) {
  RobotModel model = RobotModel::fromUrdf(test::quadrupedUrdf(), BaseType::kFloating);
  model.gravity_world.setZero();
  RobotData data(model);
  std::mt19937 rng(53);
  const int n = model.nv;
  Eigen::VectorXd x(2 * n);
  Eigen::VectorXd v0 = test::randomVector(n, 1.0, rng);
  v0.segment<3>(3) *= 0.3;  // Euler rates: stay far from pitch = +-pi/2 over the second
  x << model.nominal_configuration, v0;
  auto energy = [&](const Eigen::VectorXd& state) {
    const Eigen::VectorXd q = state.head(n), v = state.tail(n);
    return 0.5 * v.dot(crba(model, data, q) * v);
  };
  auto momentum = [&](const Eigen::VectorXd& state) {
    ccrba(model, data, state.head(n), state.tail(n));
    return Eigen::Matrix<double, 6, 1>(data.centroidal_momentum);
  };
  const double energy_0 = energy(x);
  const Eigen::Matrix<double, 6, 1> momentum_0 = momentum(x);
  const Eigen::VectorXd q_0 = x.head(n);
  const PassiveDynamics f{model, data};
  const double dt = 1e-3;
  for (int step = 0; step < 1000; ++step) {
    const Eigen::VectorXd k1 = f(x);
    const Eigen::VectorXd k2 = f(x + 0.5 * dt * k1);
    const Eigen::VectorXd k3 = f(x + 0.5 * dt * k2);
    const Eigen::VectorXd k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  EXPECT_GT((x.head(n) - q_0).norm(), 0.5);  // the robot did move, joints and base
  EXPECT_NEAR(energy(x), energy_0, 1e-6 * energy_0);
  const Eigen::Matrix<double, 6, 1> momentum_1 = momentum(x);
  EXPECT_LT((momentum_1.head<3>() - momentum_0.head<3>()).norm(),
            1e-6 * momentum_0.head<3>().norm());
  EXPECT_LT((momentum_1.tail<3>() - momentum_0.tail<3>()).norm(),
            1e-6 * momentum_0.tail<3>().norm());
}

}  // namespace
}  // namespace tether
