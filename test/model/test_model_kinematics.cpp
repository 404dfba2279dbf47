// Frame Jacobians, the CoM Jacobian and the centroidal momentum matrix against central finite
// differences of forward kinematics and of the summed link momenta; derivatives by AutoDiff.

#include <random>

#include <gtest/gtest.h>
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "test/model/model_test_util.hpp"

namespace tether {
namespace {

constexpr double kStep = 1e-6;

class KinematicsTest : public ::testing::TestWithParam<BaseType> {
 protected:
  const RobotModel model_ = RobotModel::fromUrdf(test::quadrupedUrdf(), GetParam());
};

TEST_P(KinematicsTest, FrameJacobiansMatchFiniteDifferencesOfForwardKinematics) {
  RobotData data(model_), plus(model_), minus(model_);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    computeFrameJacobians(model_, data, q);
    for (int j = 0; j < model_.nv; ++j) {
      Eigen::VectorXd q_plus = q, q_minus = q;
      q_plus(j) += kStep;
      q_minus(j) -= kStep;
      forwardKinematics(model_, plus, q_plus);
      updateFramePlacements(model_, plus);
      forwardKinematics(model_, minus, q_minus);
      updateFramePlacements(model_, minus);
      for (int k = 0; k < model_.numFrames(); ++k) {
        const Eigen::Vector3d linear =
            (plus.frame_placement[k].translation - minus.frame_placement[k].translation) /
            (2.0 * kStep);
        const Eigen::Vector3d angular =
            test::angularRate(plus.frame_placement[k].rotation, minus.frame_placement[k].rotation,
                              data.frame_placement[k].rotation, kStep);
        const Eigen::Matrix<double, 6, 1> column = data.frame_jacobian[k].col(j);
        EXPECT_LT((column.head<3>() - linear).norm(), 1e-7)
            << model_.frames[k].name << " dof " << j;
        EXPECT_LT((column.tail<3>() - angular).norm(), 1e-7)
            << model_.frames[k].name << " dof " << j;
      }
    }
  }
}

TEST_P(KinematicsTest, ComJacobianMatchesFiniteDifferencesOfCom) {
  RobotData data(model_), other(model_);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::Matrix3Xd J = jacobianCenterOfMass(model_, data, q);
    EXPECT_NEAR(data.total_mass, model_.totalMass(), 1e-12);
    EXPECT_LT((data.com - centerOfMass(model_, other, q)).norm(), 1e-12);
    for (int j = 0; j < model_.nv; ++j) {
      Eigen::VectorXd q_plus = q, q_minus = q;
      q_plus(j) += kStep;
      q_minus(j) -= kStep;
      const Eigen::Vector3d c_plus = centerOfMass(model_, other, q_plus);
      const Eigen::Vector3d c_minus = centerOfMass(model_, other, q_minus);
      EXPECT_LT((J.col(j) - (c_plus - c_minus) / (2.0 * kStep)).norm(), 1e-8) << "dof " << j;
    }
  }
}

/// h_com from the links one by one: velocities by central differences of the forward kinematics
/// along v, linear momentum m c_dot, angular momentum about the CoM (c - com) x m c_dot + I w.
Eigen::Matrix<double, 6, 1> summedLinkMomenta(const RobotModel& model, const Eigen::VectorXd& q,
                                              const Eigen::VectorXd& v) {
  RobotData data(model), plus(model), minus(model);
  const double h = 1e-6;
  forwardKinematics(model, data, q);
  forwardKinematics(model, plus, Eigen::VectorXd(q + h * v));
  forwardKinematics(model, minus, Eigen::VectorXd(q - h * v));
  const Eigen::Vector3d com = centerOfMass(model, data, q);
  forwardKinematics(model, data, q);
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
  for (int i = 0; i < model.numBodies(); ++i) {
    const BodyInertia& body = model.inertia[i];
    const Eigen::Vector3d c = data.body_placement[i].transformPoint(body.com);
    const Eigen::Vector3d c_dot = (plus.body_placement[i].transformPoint(body.com) -
                                   minus.body_placement[i].transformPoint(body.com)) /
                                  (2.0 * h);
    const Eigen::Vector3d omega =
        test::angularRate(plus.body_placement[i].rotation, minus.body_placement[i].rotation,
                          data.body_placement[i].rotation, h);
    const Eigen::Matrix3d& R = data.body_placement[i].rotation;
    linear += body.mass * c_dot;
    angular += (c - com).cross(body.mass * c_dot) + R * body.inertia_com * R.transpose() * omega;
  }
  Eigen::Matrix<double, 6, 1> momentum;
  momentum << linear, angular;
  return momentum;
}

TEST_P(KinematicsTest, CentroidalMomentumMatrixMatchesSummedLinkMomenta) {
  RobotData data(model_);
  std::mt19937 rng(13);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = test::randomConfiguration(model_, rng);
    const Eigen::VectorXd v = test::randomVector(model_.nv, 1.0, rng);
    const Eigen::Matrix<double, 6, Eigen::Dynamic> A = ccrba(model_, data, q, v);
    const Eigen::Matrix<double, 6, 1> expected = summedLinkMomenta(model_, q, v);
    EXPECT_LT((A * v - expected).norm(), 1e-7 * (1.0 + expected.norm()));
    EXPECT_LT((data.centroidal_momentum - A * v).norm(), 1e-12);
    // Column by column, so a wrong column cannot hide behind the others.
    for (int j = 0; j < model_.nv; ++j) {
      const Eigen::VectorXd e_j = Eigen::VectorXd::Unit(model_.nv, j);
      EXPECT_LT((A.col(j) - summedLinkMomenta(model_, q, e_j)).norm(), 1e-7) << "dof " << j;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Bases, KinematicsTest,
                         ::testing::Values(BaseType::kFixed, BaseType::kFloating),
                         [](const auto& info) {
                           return info.param == BaseType::kFixed ? "fixed" : "floating";
                         });

using AutoDiff24 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 24, 1>>;
using VectorAd = Eigen::Matrix<AutoDiff24, Eigen::Dynamic, 1>;

VectorAd seedConfiguration(const Eigen::VectorXd& q) {
  VectorAd q_ad(q.size());
  for (int i = 0; i < q.size(); ++i) {
    q_ad(i) = AutoDiff24(q(i), static_cast<int>(q.size()), i);
  }
  return q_ad;
}

TEST(KinematicsAutoDiff, FramePositionDerivativesEqualTheJacobian) {
  const RobotModel model = RobotModel::fromUrdf(test::quadrupedUrdf(), BaseType::kFloating);
  ASSERT_EQ(model.nv, 24);
  RobotData data(model);
  RobotDataTpl<AutoDiff24> data_ad(model);
  std::mt19937 rng(17);
  const Eigen::VectorXd q = test::randomConfiguration(model, rng);
  computeFrameJacobians(model, data, q);
  forwardKinematics(model, data_ad, seedConfiguration(q));
  updateFramePlacements(model, data_ad);
  for (const char* name : {"ee", "ft_sensor", "LF_FOOT", "RH_FOOT"}) {
    const int k = model.frameIndex(name);
    for (int r = 0; r < 3; ++r) {
      const AutoDiff24& x = data_ad.frame_placement[k].translation(r);
      EXPECT_NEAR(x.value(), data.frame_placement[k].translation(r), 1e-14);
      EXPECT_LT((x.derivatives().transpose() - data.frame_jacobian[k].row(r)).norm(), 1e-12)
          << name << " row " << r;
    }
  }
}

TEST(KinematicsAutoDiff, CentroidalMomentumDerivativeMatchesFiniteDifferences) {
  const RobotModel model = RobotModel::fromUrdf(test::quadrupedUrdf(), BaseType::kFloating);
  RobotData data(model);
  RobotDataTpl<AutoDiff24> data_ad(model);
  std::mt19937 rng(19);
  const Eigen::VectorXd q = test::randomConfiguration(model, rng);
  const Eigen::VectorXd v = test::randomVector(model.nv, 1.0, rng);
  const VectorAd v_ad = v.cast<AutoDiff24>();
  ccrba(model, data_ad, seedConfiguration(q), v_ad);
  for (int j = 0; j < model.nv; ++j) {
    Eigen::VectorXd q_plus = q, q_minus = q;
    q_plus(j) += kStep;
    q_minus(j) -= kStep;
    ccrba(model, data, q_plus, v);
    const Eigen::Matrix<double, 6, 1> h_plus = data.centroidal_momentum;
    ccrba(model, data, q_minus, v);
    const Eigen::Matrix<double, 6, 1> dh_dqj = (h_plus - data.centroidal_momentum) / (2 * kStep);
    for (int r = 0; r < 6; ++r) {
      EXPECT_NEAR(data_ad.centroidal_momentum(r).derivatives()(j), dh_dqj(r), 1e-6)
          << "row " << r << " dof " << j;
    }
  }
}

}  // namespace
}  // namespace tether
