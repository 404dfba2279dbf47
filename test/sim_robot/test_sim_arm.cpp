// The fixed-base arm in Bullet against the rigid-body model: accelerations from the mass matrix,
// joint limits, torque saturation, and the F/T sensor against known contact forces.

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "sim_test_util.hpp"

namespace tether {
namespace {

constexpr double kG = 9.81;

/// Model order <-> simulator order for the arm (no base coordinates).
Eigen::VectorXd toModel(const sim_test::Rig& rig, const Eigen::VectorXd& sim_order) {
  Eigen::VectorXd out(rig.model.nv);
  for (std::size_t k = 0; k < rig.model.joint_names.size(); ++k) {
    out(static_cast<Eigen::Index>(k)) = sim_order(rig.world.jointIndex(rig.model.joint_names[k]));
  }
  return out;
}

// One step from (q, v) with torque tau: Bullet's velocity change over dt must be the model's
// M(q)^-1 (tau - h(q, v)) (semi-implicit Euler integrates the acceleration at the step's start).
TEST(SimArm, AccelerationsMatchTheModelMassMatrix) {
  sim_test::Rig rig(sim_test::armSettings());
  RobotData data(rig.model);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = rig.world.numJoints();
  int trials = 0;
  double worst = 0.0;
  for (int attempt = 0; attempt < 100 && trials < 20; ++attempt) {
    Eigen::VectorXd q(n), v(n), tau(n);
    for (int j = 0; j < n; ++j) {
      const SimJoint& joint = rig.world.robot().joints[j];
      q(j) = 0.6 * joint.upper * unit(rng);
      v(j) = 1.0 * unit(rng);
      tau(j) = 0.5 * joint.effort * unit(rng);
    }
    rig.world.reset(q);
    rig.world.setVelocity(v);
    rig.world.step(tau);
    if (!rig.world.contacts().empty()) continue;  // a self-contact: not a free-space trial
    ++trials;
    const Eigen::VectorXd a_sim = (rig.world.state().joint_velocity - v) / rig.world.timeStep();
    const Eigen::VectorXd q_m = toModel(rig, q), v_m = toModel(rig, v), tau_m = toModel(rig, tau);
    const Eigen::MatrixXd M = crba(rig.model, data, q_m);
    const Eigen::VectorXd h = nonLinearEffects(rig.model, data, q_m, v_m);
    const Eigen::VectorXd a_model = M.ldlt().solve(tau_m - h);
    const double error = (toModel(rig, a_sim) - a_model).norm() / a_model.norm();
    worst = std::max(worst, error);
    EXPECT_LT(error, 0.01) << "trial " << trials;
  }
  EXPECT_GE(trials, 10);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

// A saturated request gives exactly the same motion as the effort limit itself.
TEST(SimArm, TorquesSaturateAtTheEffortLimits) {
  sim_test::Rig over(sim_test::armSettings());
  sim_test::Rig exact(sim_test::armSettings());
  const Eigen::VectorXd effort = sim_test::effortLimits(over.world);
  Eigen::VectorXd request = Eigen::VectorXd::Constant(over.world.numJoints(), 1000.0);
  request(1) = -1000.0;
  Eigen::VectorXd limit = effort;
  limit(1) = -effort(1);
  for (int i = 0; i < 20; ++i) {
    over.world.step(request);
    exact.world.step(limit);
    EXPECT_EQ(over.world.state().joint_torque, limit);
  }
  EXPECT_EQ(over.world.state().joint_position, exact.world.state().joint_position);
  EXPECT_EQ(over.world.state().joint_velocity, exact.world.state().joint_velocity);
  EXPECT_GT(over.world.state().joint_velocity.norm(), 0.1);
}

// The yaw joint driven at full torque runs into its +3 rad limit and stays there.
TEST(SimArm, JointLimitStopsASaturatedJoint) {
  sim_test::Rig rig(sim_test::armSettings());
  const int yaw = rig.world.jointIndex("arm_joint1");
  const double upper = rig.world.robot().joints[yaw].upper;
  double highest = -10.0;
  for (int i = 0; i < 3000; ++i) {
    Eigen::VectorXd tau = rig.hold.torque(rig.world.state());
    tau(yaw) = 1000.0;
    rig.world.step(tau);
    highest = std::max(highest, rig.world.state().joint_position(yaw));
    ASSERT_EQ(rig.world.state().joint_torque(yaw), 40.0);
  }
  EXPECT_LT(highest, upper + 0.02);
  EXPECT_NEAR(rig.world.state().joint_position(yaw), upper, 0.02);
  EXPECT_NEAR(rig.world.state().joint_velocity(yaw), 0.0, 0.01);
}

// With no contact and the arm at rest, the sensor carries only what hangs beyond it: the weight
// of ft_sensor, tool and ee (0.32 kg), at their common centre of mass.
TEST(SimArm, ForceTorqueSensorReadsTheToolWeightInFreeSpace) {
  sim_test::Rig rig(sim_test::armSettings());
  for (int i = 0; i < 2000; ++i) rig.world.step(rig.hold.torque(rig.world.state()));
  const SimState& s = rig.world.state();
  ASSERT_LT(s.joint_velocity.norm(), 1e-4);
  EXPECT_FALSE(s.ft_in_contact);
  const Transform sensor = rig.world.linkPose("ft_sensor");
  const double distal_mass = 0.1 + 0.2 + 0.02;
  // CoM of the distal links along the sensor z: (0.1 * 0.01 + 0.2 * 0.05 + 0.02 * 0.08) / 0.32.
  const Eigen::Vector3d com_sensor(0.0, 0.0, (0.1 * 0.01 + 0.2 * 0.05 + 0.02 * 0.08) / 0.32);
  const Eigen::Vector3d weight_world(0.0, 0.0, -distal_mass * kG);
  const Eigen::Vector3d force = sensor.rotation.transpose() * weight_world;
  const Eigen::Vector3d torque = com_sensor.cross(force);
  EXPECT_LT((s.ft_wrench_sensor.head<3>() - force).norm(), 1e-3);
  EXPECT_LT((s.ft_wrench_sensor.tail<3>() - torque).norm(), 1e-4);
  EXPECT_GT(torque.norm(), 0.05);  // the arm's nominal wrist is tilted: the torque is not trivial
}

// The arm presses its tool tip on the block with tau = g(q) - J_c(q)^T f_d - K_d v, J_c the
// Jacobian of the sphere's lowest point. At rest any equilibrium has contact force f_d (J_c has
// full row rank), so the sensor must read f_d plus the tool weight, and the matching torque.
TEST(SimArm, ForceTorqueSensorReadsTheCommandedContactForce) {
  SimSettings settings = sim_test::armSettings();
  sim_test::Rig rig(settings);
  // Tool pointing down in front of the pedestal: joints 2, 3, 5 sum to pi.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(rig.world.numJoints());
  q(rig.world.jointIndex("arm_joint2")) = 0.5;
  q(rig.world.jointIndex("arm_joint3")) = 1.6;
  q(rig.world.jointIndex("arm_joint5")) = std::numbers::pi - 2.1;
  rig.world.reset(q);
  const double tip_radius = 0.015;
  const Eigen::Vector3d ee = rig.world.linkPose("ee").translation;
  settings.block_enabled = true;
  settings.block.size = Eigen::Vector3d(0.2, 0.2, 0.2);
  settings.block.position_world =
      Eigen::Vector3d(ee.x(), ee.y(), ee.z() - tip_radius - 0.002 - 0.1);
  settings.block.friction = 0.5;
  settings.block.contact_stiffness = 3.0e4;
  settings.block.contact_damping = 300.0;
  sim_test::Rig press(settings);
  press.world.reset(q);

  const Eigen::Vector3d f_d(4.0, -2.0, 25.0);  // on the tool, from the block
  RobotData data(press.model);
  const int ee_frame = press.model.frameIndex("ee");
  Eigen::VectorXd q_model(press.model.nq);
  Eigen::VectorXd tau(press.world.numJoints());
  Eigen::Vector3d contact_point = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3000; ++i) {
    const SimState& s = press.world.state();
    const Eigen::VectorXd& gravity = press.hold.gravityCompensation(s);
    press.hold.toModelConfiguration(s, q_model);
    forwardKinematics(press.model, data, q_model);
    updateFramePlacements(press.model, data);
    const auto& J = frameJacobian(press.model, data, ee_frame);
    const Eigen::Vector3d offset(0.0, 0.0, -tip_radius);  // lowest point of the tip sphere
    contact_point = data.frame_placement[ee_frame].translation + offset;
    const Eigen::Matrix<double, 3, Eigen::Dynamic> J_c =
        J.topRows<3>() - skew<double>(offset) * J.bottomRows<3>();
    const Eigen::VectorXd tau_model = -J_c.transpose() * f_d;
    for (int j = 0; j < press.world.numJoints(); ++j) {
      const int k = press.world.jointIndex(press.model.joint_names[j]);
      tau(k) = tau_model(j);
    }
    tau += gravity - press.hold.kd().cwiseProduct(s.joint_velocity);
    press.world.step(tau);
  }
  const SimState& s = press.world.state();
  ASSERT_TRUE(s.ft_in_contact);
  ASSERT_LT(s.joint_velocity.norm(), 1e-3);

  const Transform sensor = press.world.linkPose("ft_sensor");
  const double distal_mass = 0.32;
  const Eigen::Vector3d com_world =
      sensor.transformPoint(Eigen::Vector3d(0.0, 0.0, (0.001 + 0.01 + 0.0016) / 0.32));
  const Eigen::Vector3d weight(0.0, 0.0, -distal_mass * kG);
  const Eigen::Vector3d force_world = f_d + weight;
  const Eigen::Vector3d torque_world = (contact_point - sensor.translation).cross(f_d) +
                                       (com_world - sensor.translation).cross(weight);
  const Eigen::Vector3d force = sensor.rotation.transpose() * force_world;
  const Eigen::Vector3d torque = sensor.rotation.transpose() * torque_world;
  EXPECT_LT((s.ft_wrench_sensor.head<3>() - force).norm(), 0.02 * f_d.norm())
      << "read " << s.ft_wrench_sensor.head<3>().transpose() << " expected " << force.transpose();
  EXPECT_LT((s.ft_wrench_sensor.tail<3>() - torque).norm(), 0.02 * torque.norm() + 1e-3)
      << "read " << s.ft_wrench_sensor.tail<3>().transpose() << " expected " << torque.transpose();
  // The block pushes on the tool and nothing else.
  const std::vector<SimContact> contacts = press.world.contacts();
  ASSERT_FALSE(contacts.empty());
  for (const SimContact& contact : contacts) {
    EXPECT_EQ(contact.link, "ee");
    EXPECT_EQ(contact.other, "block");
  }
}

}  // namespace
}  // namespace tether
