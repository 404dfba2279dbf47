// The simulator's side of the robot interface: the joint order it shares with the model (the
// wire's), and its state as a RobotState.

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/model/robot_model.hpp"
#include "sim_robot/inprocess_robot.hpp"
#include "sim_robot/robot_state_conversion.hpp"
#include "sim_robot/sim_world.hpp"
#include "test/sim_robot/sim_test_util.hpp"

namespace tether {
namespace {

void expectSimulatorOrderIsTheModels(const SimSettings& settings, int expected_joints) {
  const SimWorld world(settings);
  const RobotModel model = RobotModel::fromUrdf(settings.urdf_path, settings.base_type);
  ASSERT_EQ(static_cast<int>(model.joint_names.size()), expected_joints);
  ASSERT_EQ(world.numJoints(), expected_joints);
  for (int j = 0; j < expected_joints; ++j) {
    EXPECT_EQ(world.jointNames()[j], model.joint_names[j]) << settings.urdf_path << " joint " << j;
  }
}

TEST(JointOrder, SimulatorListsTheQuadrupedManipulatorsJointsAsTheModel) {
  expectSimulatorOrderIsTheModels(sim_test::quadrupedSettings(), 18);
}

TEST(JointOrder, SimulatorListsTheFixedBaseArmsJointsAsTheModel) {
  expectSimulatorOrderIsTheModels(sim_test::armSettings(), 6);
}

// Siblings whose document order is not alphabetical (urdfdom's child order): the simulator lists
// them as the model does, depth first in document order.
TEST(JointOrder, SiblingsOutOfAlphabeticalOrderKeepTheModelsOrder) {
  SimSettings settings = sim_test::armSettings();
  settings.urdf_path = std::string(TETHER_TEST_DATA_DIR) + "/siblings_out_of_order.urdf";
  const SimWorld world(settings);
  const RobotModel model = RobotModel::fromUrdf(settings.urdf_path, settings.base_type);
  ASSERT_EQ(model.joint_names, (std::vector<std::string>{"z_joint", "a_joint"}));
  EXPECT_EQ(world.jointNames(), model.joint_names);
  SimClock clock;
  InProcessRobot robot(settings, clock);
  EXPECT_EQ(robot.numJoints(), 2);
}

// A model of another robot: the error names the file and both joints at the first difference.
TEST(JointOrder, AModelWithOtherJointsIsAnErrorNamingBoth) {
  const SimWorld world(sim_test::armSettings());
  const RobotModel model = RobotModel::fromUrdf(
      sim_test::projectPath("deploy/robots/quadruped_manipulator.urdf"), BaseType::kFloating);
  try {
    checkWireJointOrder(world, model);
    FAIL() << "the arm simulator was accepted for the quadruped's model";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("arm_fixed_base.urdf"), std::string::npos) << what;
    EXPECT_NE(what.find("6 vs 18 joints"), std::string::npos) << what;
    EXPECT_NE(what.find("index 0: simulator 'arm_joint1', model 'LF_HAA'"), std::string::npos)
        << what;
  }
}

TEST(RobotStateConversion, CarriesEveryFieldWithTheWrenchInTheWorldFrame) {
  SimState s;
  s.joint_position = Eigen::Vector3d(0.1, 0.2, 0.3);
  s.joint_velocity = Eigen::Vector3d(-1.0, -2.0, -3.0);
  s.joint_torque = Eigen::Vector3d(5.0, 6.0, 7.0);
  s.base_pose_world.translation = Eigen::Vector3d(1.0, 2.0, 0.5);
  // Base yawed by 90 degrees: quaternion (cos 45, 0, 0, sin 45).
  s.base_pose_world.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  s.base_linear_velocity_world = Eigen::Vector3d(0.1, 0.0, 0.0);
  s.base_angular_velocity_world = Eigen::Vector3d(0.0, 0.0, 0.4);
  s.feet.resize(4);
  s.feet[0].in_contact = true;
  s.feet[2].in_contact = true;
  // Sensor frame rolled by 90 degrees about x: sensor y is world z, sensor z is world -y.
  s.ft_sensor_pose_world.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).matrix();
  s.ft_wrench_sensor << 1.0, 2.0, 3.0, 0.1, 0.2, 0.3;

  tether_RobotState m{};
  m.q[3] = 99.0;  // past num_joints: untouched
  toRobotState(s, 17, 123456789, 3, m);
  EXPECT_EQ(m.seq, 17u);
  EXPECT_EQ(m.stamp_ns, 123456789);
  EXPECT_EQ(m.num_joints, 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(m.q[j], s.joint_position(j));
    EXPECT_EQ(m.dq[j], s.joint_velocity(j));
    EXPECT_EQ(m.tau[j], s.joint_torque(j));
  }
  EXPECT_EQ(m.q[3], 99.0);
  EXPECT_EQ(m.base_pose_world.position[0], 1.0);
  EXPECT_EQ(m.base_pose_world.position[2], 0.5);
  EXPECT_NEAR(m.base_pose_world.orientation[0], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(m.base_pose_world.orientation[1], 0.0, 1e-15);
  EXPECT_NEAR(m.base_pose_world.orientation[2], 0.0, 1e-15);
  EXPECT_NEAR(m.base_pose_world.orientation[3], std::sqrt(0.5), 1e-15);
  EXPECT_EQ(m.base_twist_world[0], 0.1);
  EXPECT_EQ(m.base_twist_world[5], 0.4);
  EXPECT_TRUE(m.contact[0]);
  EXPECT_FALSE(m.contact[1]);
  EXPECT_TRUE(m.contact[2]);
  EXPECT_FALSE(m.contact[3]);
  // R_x(90) (1, 2, 3) = (1, -3, 2); (0.1, 0.2, 0.3) -> (0.1, -0.3, 0.2).
  EXPECT_NEAR(m.ft_force_world[0], 1.0, 1e-12);
  EXPECT_NEAR(m.ft_force_world[1], -3.0, 1e-12);
  EXPECT_NEAR(m.ft_force_world[2], 2.0, 1e-12);
  EXPECT_NEAR(m.ft_torque_world[0], 0.1, 1e-12);
  EXPECT_NEAR(m.ft_torque_world[1], -0.3, 1e-12);
  EXPECT_NEAR(m.ft_torque_world[2], 0.2, 1e-12);
}

}  // namespace
}  // namespace tether
