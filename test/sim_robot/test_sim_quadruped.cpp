// The quadruped manipulator in Bullet: free fall, standing with the hold controller, foot forces
// against the weight, and bit-identical lockstep runs.

#include <algorithm>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "common/model/dynamics.hpp"
#include "common/rotations.hpp"
#include "sim_test_util.hpp"

namespace tether {
namespace {

constexpr double kG = 9.81;

// Free fall with zero torques: every link falls alike, so the joints stay put and the base
// follows the parabola. Bullet integrates semi-implicitly (v += a dt, then x += v dt), which
// lags the parabola by g dt t / 2: 0.37 mm at 4 kHz after 0.3 s, 1.5 mm at 1 kHz.
TEST(SimQuadruped, FreeFallFollowsTheParabolaAtFourKilohertz) {
  SimSettings settings = sim_test::quadrupedSettings();
  settings.rate_hz = 4000.0;
  sim_test::Rig rig(settings);
  Transform start = rig.hold.nominalBasePose();
  start.translation.z() = 2.0;
  rig.world.reset(rig.hold.nominalJointPosition(), start);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(rig.world.numJoints());
  double worst = 0.0;
  while (rig.world.state().time_s < 0.3 - 1e-9) {
    rig.world.step(zero);
    const SimState& s = rig.world.state();
    const double expected = 2.0 - 0.5 * kG * s.time_s * s.time_s;
    worst = std::max(worst, std::abs(s.base_pose_world.translation.z() - expected));
    ASSERT_NEAR(s.base_linear_velocity_world.z(), -kG * s.time_s, 1e-9);
  }
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(worst, 0.2e-3);  // the integrator's lag is there: the comparison is not vacuous
  EXPECT_LT((rig.world.state().joint_position - rig.hold.nominalJointPosition()).norm(), 1e-9);
  EXPECT_NEAR(rig.world.state().base_pose_world.translation.x(), 0.0, 1e-12);
}

// At the default 1 kHz the fall matches the semi-implicit Euler recursion exactly:
// z_n = z_0 - g dt^2 n (n + 1) / 2. Any damping (Bullet's default 0.04) or lost gravity fails it.
TEST(SimQuadruped, FreeFallMatchesSemiImplicitEulerAtOneKilohertz) {
  sim_test::Rig rig(sim_test::quadrupedSettings());
  Transform start = rig.hold.nominalBasePose();
  start.translation.z() = 2.0;
  rig.world.reset(rig.hold.nominalJointPosition(), start);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(rig.world.numJoints());
  const double dt = rig.world.timeStep();
  for (int n = 1; n <= 300; ++n) {
    rig.world.step(zero);
    const double expected = 2.0 - kG * dt * dt * n * (n + 1) / 2.0;
    ASSERT_NEAR(rig.world.state().base_pose_world.translation.z(), expected, 1e-9) << "step " << n;
  }
}

// In the air, one step from a random state: Bullet's base and joint accelerations must be the
// model's M(q)^-1 (S^T tau - h(q, v)) in the paper's base coordinates (position, ZYX Euler
// angles), with omega_dot = E(e) e_ddot + dE/dt e_dot. The base CoM is the root origin here.
TEST(SimQuadruped, FloatingBaseAccelerationsMatchTheModel) {
  sim_test::Rig rig(sim_test::quadrupedSettings());
  RobotData data(rig.model);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = rig.world.numJoints();
  const int nv = rig.model.nv;
  std::vector<int> model_joint(n);
  for (int j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < rig.model.joint_names.size(); ++k) {
      if (rig.model.joint_names[k] == rig.world.jointNames()[j])
        model_joint[j] = 6 + static_cast<int>(k);
    }
  }
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = rig.hold.nominalJointPosition(), v(n), tau(n);
    for (int j = 0; j < n; ++j) {
      q(j) += 0.3 * unit(rng);
      v(j) = unit(rng);
      tau(j) = 0.3 * rig.world.robot().joints[j].effort * unit(rng);
    }
    const Eigen::Vector3d euler(0.5 * unit(rng), 0.3 * unit(rng), 0.3 * unit(rng));
    Transform base;
    base.translation = Eigen::Vector3d(0.1, -0.2, 3.0);
    base.rotation = eulerZyxToRotation<double>(euler);
    const Eigen::Vector3d v_base(unit(rng), unit(rng), unit(rng));
    const Eigen::Vector3d omega(unit(rng), unit(rng), unit(rng));
    rig.world.reset(q, base);
    rig.world.setVelocity(v, v_base, omega);
    const SimState before = rig.world.state();
    rig.world.step(tau);
    ASSERT_TRUE(rig.world.contacts().empty());
    const SimState& after = rig.world.state();
    const double dt = rig.world.timeStep();

    Eigen::VectorXd q_m(nv), v_m = Eigen::VectorXd::Zero(nv), tau_m = Eigen::VectorXd::Zero(nv);
    rig.hold.toModelConfiguration(before, q_m);
    const Eigen::Vector3d euler_rates = angularVelocityWorldToEulerZyxRates<double>(euler) * omega;
    v_m.head<3>() = v_base;
    v_m.segment<3>(3) = euler_rates;
    for (int j = 0; j < n; ++j) {
      v_m(model_joint[j]) = v(j);
      tau_m(model_joint[j]) = tau(j);
    }
    const Eigen::MatrixXd M = crba(rig.model, data, q_m);
    const Eigen::VectorXd h = nonLinearEffects(rig.model, data, q_m, v_m);
    const Eigen::VectorXd a = M.ldlt().solve(tau_m - h);
    const double step = 1e-6;
    const Eigen::Matrix3d E_dot =
        (eulerZyxRatesToAngularVelocityWorld<double>(Eigen::Vector3d(euler + step * euler_rates)) -
         eulerZyxRatesToAngularVelocityWorld<double>(Eigen::Vector3d(euler - step * euler_rates))) /
        (2.0 * step);
    const Eigen::Vector3d omega_dot_model =
        eulerZyxRatesToAngularVelocityWorld<double>(euler) * a.segment<3>(3) + E_dot * euler_rates;

    Eigen::VectorXd a_sim(6 + n), a_model(6 + n);
    a_sim.head<3>() = (after.base_linear_velocity_world - v_base) / dt;
    a_sim.segment<3>(3) = (after.base_angular_velocity_world - omega) / dt;
    a_model.head<3>() = a.head<3>();
    a_model.segment<3>(3) = omega_dot_model;
    for (int j = 0; j < n; ++j) {
      a_sim(6 + j) = (after.joint_velocity(j) - v(j)) / dt;
      a_model(6 + j) = a(model_joint[j]);
    }
    EXPECT_LT((a_sim - a_model).norm(), 0.01 * a_model.norm())
        << "trial " << trial << "\nsim   " << a_sim.transpose() << "\nmodel "
        << a_model.transpose();
  }
}

struct StandingRun {
  double max_base_drift = 0.0;
  double max_tilt = 0.0;
  double max_foot_slide = 0.0;
  int min_feet_in_contact = 4;
};

StandingRun standFor(sim_test::Rig& rig, double duration_s) {
  StandingRun run;
  const Eigen::Vector3d base_start = rig.world.state().base_pose_world.translation;
  const Eigen::Matrix3d rotation_start = rig.world.state().base_pose_world.rotation;
  std::vector<Eigen::Vector3d> feet_start;
  for (const std::string& foot : rig.settings.foot_links) {
    feet_start.push_back(rig.world.linkPose(foot).translation);
  }
  const int steps = static_cast<int>(duration_s / rig.world.timeStep() + 0.5);
  for (int i = 0; i < steps; ++i) {
    rig.world.step(rig.hold.torque(rig.world.state()));
    const SimState& s = rig.world.state();
    run.max_base_drift =
        std::max(run.max_base_drift, (s.base_pose_world.translation - base_start).norm());
    const Eigen::AngleAxisd tilt(rotation_start.transpose() * s.base_pose_world.rotation);
    run.max_tilt = std::max(run.max_tilt, std::abs(tilt.angle()));
    int in_contact = 0;
    for (const FootContact& foot : s.feet) in_contact += foot.in_contact ? 1 : 0;
    run.min_feet_in_contact = std::min(run.min_feet_in_contact, in_contact);
    if (i % 100 == 0 || i == steps - 1) {
      for (std::size_t k = 0; k < feet_start.size(); ++k) {
        const Eigen::Vector3d p = rig.world.linkPose(rig.settings.foot_links[k]).translation;
        run.max_foot_slide = std::max(run.max_foot_slide, (p - feet_start[k]).head<2>().norm());
      }
    }
  }
  return run;
}

TEST(SimQuadruped, StandsTenSecondsWithHoldController) {
  sim_test::Rig rig(sim_test::quadrupedSettings());
  const StandingRun run = standFor(rig, 10.0);
  EXPECT_LT(run.max_base_drift, 0.01);
  EXPECT_LT(run.max_tilt, 0.01);
  EXPECT_LT(run.max_foot_slide, 1e-3);
  RecordProperty("max_base_drift_m", std::to_string(run.max_base_drift));
  RecordProperty("max_foot_slide_m", std::to_string(run.max_foot_slide));
  EXPECT_EQ(run.min_feet_in_contact, 4);
  EXPECT_NEAR(rig.world.state().joint_velocity.norm(), 0.0, 1e-3);
}

// Without the contact-consistent compensation (PD around the nominal pose only) the robot sags:
// the standing test above is sensitive to the model's gravity compensation.
TEST(SimQuadruped, WithoutGravityCompensationTheBaseSags) {
  SimSettings settings = sim_test::quadrupedSettings();
  sim_test::Rig rig(settings);
  const double z0 = rig.world.state().base_pose_world.translation.z();
  const Eigen::VectorXd& kp = rig.hold.kp();
  const Eigen::VectorXd& kd = rig.hold.kd();
  for (int i = 0; i < 2000; ++i) {
    const SimState& s = rig.world.state();
    const Eigen::VectorXd tau =
        kp.cwiseProduct(rig.hold.nominalJointPosition() - s.joint_position) -
        kd.cwiseProduct(s.joint_velocity);
    rig.world.step(tau);
  }
  EXPECT_GT(z0 - rig.world.state().base_pose_world.translation.z(), 0.005);
}

TEST(SimQuadruped, FootForcesAtRestCarryTheWeight) {
  sim_test::Rig rig(sim_test::quadrupedSettings());
  standFor(rig, 2.0);
  const SimState& s = rig.world.state();
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (const FootContact& foot : s.feet) {
    EXPECT_TRUE(foot.in_contact);
    EXPECT_GT(foot.force_world.z(), 0.1 * rig.world.totalMass() * kG / 4.0);
    total += foot.force_world;
  }
  const double weight = rig.model.totalMass() * kG;
  EXPECT_NEAR(total.z(), weight, 0.01 * weight);
  EXPECT_LT(total.head<2>().norm(), 0.01 * weight);
  // Only the feet touch anything.
  for (const SimContact& contact : rig.world.contacts()) {
    EXPECT_NE(
        std::find(rig.settings.foot_links.begin(), rig.settings.foot_links.end(), contact.link),
        rig.settings.foot_links.end())
        << contact.link << " touches " << contact.other;
  }
}

// The arm folded backwards lands on the LiDAR cage (its top is at the upper arm's underside when
// horizontal, q2 = -pi/2) and stops there, short of the -1.75 rad it is driven to; without
// self-collision it reaches it.
double foldArmBackwards(bool self_collision, std::vector<SimContact>* contacts) {
  SimSettings settings = sim_test::quadrupedSettings();
  settings.self_collision = self_collision;
  sim_test::Rig rig(settings);
  Eigen::VectorXd q = rig.hold.nominalJointPosition();
  const int shoulder = rig.world.jointIndex("arm_joint2");
  for (const char* joint : {"arm_joint2", "arm_joint3", "arm_joint5"})
    q(rig.world.jointIndex(joint)) = 0.0;
  rig.world.reset(q, rig.hold.nominalBasePose());
  q(shoulder) = -1.75;
  rig.hold.setReference(q);
  for (int i = 0; i < 3000; ++i) rig.world.step(rig.hold.torque(rig.world.state()));
  if (contacts != nullptr) *contacts = rig.world.contacts();
  return rig.world.state().joint_position(shoulder);
}

TEST(SimQuadruped, SelfCollisionStopsTheArmOnTheLidarCage) {
  std::vector<SimContact> contacts;
  const double stopped = foldArmBackwards(true, &contacts);
  EXPECT_GT(stopped, -1.65);
  EXPECT_LT(stopped, -1.4);
  bool on_cage = false;
  for (const SimContact& contact : contacts) {
    on_cage = on_cage ||
              (contact.other == "lidar_cage" && contact.link.rfind("arm_link", 0) == 0) ||
              (contact.link == "lidar_cage" && contact.other.rfind("arm_link", 0) == 0);
  }
  EXPECT_TRUE(on_cage);
  EXPECT_NEAR(foldArmBackwards(false, nullptr), -1.75, 0.05);
}

bool bitIdentical(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

template <typename Derived>
bool bitIdenticalFixed(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  return std::memcmp(a.derived().data(), b.derived().data(), sizeof(double) * a.size()) == 0;
}

// Two lockstep runs with the same inputs (hold controller plus seeded torque noise, contacts,
// self-collision) produce bit-identical states at every step.
TEST(SimQuadruped, LockstepRunsAreBitIdentical) {
  sim_test::Rig a(sim_test::quadrupedSettings());
  sim_test::Rig b(sim_test::quadrupedSettings());
  std::mt19937_64 noise_a(7), noise_b(7);
  // One distribution per engine: a normal distribution caches its second draw.
  std::normal_distribution<double> unit_a(0.0, 1.0), unit_b(0.0, 1.0);
  Eigen::VectorXd tau_a(a.world.numJoints()), tau_b(b.world.numJoints());
  double moved = 0.0;
  for (int i = 0; i < 2000; ++i) {
    tau_a = a.hold.torque(a.world.state());
    tau_b = b.hold.torque(b.world.state());
    for (int j = 0; j < tau_a.size(); ++j) {
      tau_a(j) += 20.0 * unit_a(noise_a);
      tau_b(j) += 20.0 * unit_b(noise_b);
    }
    a.world.step(tau_a);
    b.world.step(tau_b);
    const SimState& sa = a.world.state();
    const SimState& sb = b.world.state();
    ASSERT_TRUE(bitIdentical(sa.joint_position, sb.joint_position)) << "step " << i;
    ASSERT_TRUE(bitIdentical(sa.joint_velocity, sb.joint_velocity)) << "step " << i;
    ASSERT_TRUE(bitIdenticalFixed(sa.base_pose_world.translation, sb.base_pose_world.translation));
    ASSERT_TRUE(bitIdenticalFixed(sa.base_pose_world.rotation, sb.base_pose_world.rotation));
    ASSERT_TRUE(bitIdenticalFixed(sa.base_linear_velocity_world, sb.base_linear_velocity_world));
    ASSERT_TRUE(bitIdenticalFixed(sa.ft_wrench_sensor, sb.ft_wrench_sensor));
    for (std::size_t k = 0; k < sa.feet.size(); ++k) {
      ASSERT_TRUE(bitIdenticalFixed(sa.feet[k].force_world, sb.feet[k].force_world));
    }
    moved = std::max(moved, sa.joint_velocity.norm());
  }
  EXPECT_GT(moved, 0.1);  // the noise made the robot move, so the comparison covers dynamics
}

// The measured state adds seeded noise of the configured size; the ground truth stays exact.
TEST(SimQuadruped, MeasurementNoiseHasTheConfiguredSpread) {
  SimSettings settings = sim_test::quadrupedSettings();
  settings.noise.joint_position = 0.01;
  settings.noise.ft_force = 0.5;
  sim_test::Rig rig(settings);
  double sum_sq = 0.0, sum_sq_ft = 0.0;
  int n = 0;
  for (int i = 0; i < 500; ++i) {
    rig.world.step(rig.hold.torque(rig.world.state()));
    const SimState& truth = rig.world.state();
    const SimState& measured = rig.world.measurement();
    sum_sq += (measured.joint_position - truth.joint_position).squaredNorm();
    sum_sq_ft += (measured.ft_wrench_sensor - truth.ft_wrench_sensor).head<3>().squaredNorm();
    n += static_cast<int>(truth.joint_position.size());
    EXPECT_EQ(measured.base_pose_world.translation, truth.base_pose_world.translation);
  }
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.01, 0.001);
  EXPECT_NEAR(std::sqrt(sum_sq_ft / (3 * 500)), 0.5, 0.05);
}

}  // namespace
}  // namespace tether
