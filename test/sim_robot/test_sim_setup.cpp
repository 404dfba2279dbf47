// Building the simulation: URDF to Bullet (inertia frames, errors), the scene configuration
// (deploy/sim.yaml and its error messages), and the snapshot drawing.

#include <filesystem>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "common/model/dynamics.hpp"
#include "sim_robot/snapshot.hpp"
#include "sim_robot/urdf_description.hpp"
#include "sim_test_util.hpp"

namespace tether {
namespace {

using ::testing::HasSubstr;

std::string dataPath(const std::string& name) {
  return std::string(TETHER_TEST_DATA_DIR) + "/" + name;
}

TEST(SimSetup, DescribesTheQuadrupedFromItsUrdf) {
  const RobotDescription robot =
      describeUrdf(sim_test::projectPath("deploy/robots/quadruped_manipulator.urdf"), false);
  // 28 URDF links, 9 of them on fixed joints (feet, lidar cage, arm mount, F/T, tool, ee): 19
  // bodies, every link still a frame.
  EXPECT_EQ(robot.links.size(), 19u);
  EXPECT_EQ(robot.frames.size(), 28u);
  EXPECT_EQ(robot.joints.size(), 18u);
  EXPECT_EQ(robot.links[0].name, "base");
  EXPECT_EQ(robot.links[robot.findLink("LF_FOOT")].name, "LF_SHANK");
  EXPECT_NEAR(robot.totalMass(), 49.82, 1e-9);
  for (std::size_t i = 1; i < robot.links.size(); ++i) {
    EXPECT_LT(robot.links[i].parent, static_cast<int>(i)) << robot.links[i].name;
  }
  // LF_HIP's centre of mass sits at (0.025, 0.04, 0) in its link frame.
  const SimLink& hip = robot.links[robot.findLink("LF_HIP")];
  EXPECT_LT((hip.com_to_link.inverse().translation - Eigen::Vector3d(0.025, 0.04, 0)).norm(),
            1e-12);
  const SimJoint& knee = robot.joints[static_cast<std::size_t>(
      std::find_if(robot.joints.begin(), robot.joints.end(),
                   [](const SimJoint& j) { return j.name == "LF_KFE"; }) -
      robot.joints.begin())];
  EXPECT_EQ(knee.lower, -2.6);
  EXPECT_EQ(knee.upper, 0.0);
  EXPECT_EQ(knee.effort, 85.0);
}

// Products of inertia and rotated inertial frames: Bullet takes principal moments only, so the
// simulator diagonalizes; its accelerations must still match the model's M^-1 (tau - h).
TEST(SimSetup, RotatedFullInertiasGiveTheModelsAccelerations) {
  SimSettings settings = sim_test::armSettings();
  settings.urdf_path = dataPath("tilted_inertia.urdf");
  settings.gravity_world = Eigen::Vector3d(0.0, 0.0, -9.81);
  SimWorld world(settings);
  const RobotModel model = RobotModel::fromUrdf(settings.urdf_path, BaseType::kFixed);
  RobotData data(model);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(2), v(2), tau(2);
    for (int j = 0; j < 2; ++j) {
      q(j) = 2.0 * unit(rng);
      v(j) = 2.0 * unit(rng);
      tau(j) = 20.0 * unit(rng);
    }
    world.reset(q);
    world.setVelocity(v);
    world.step(tau);
    const Eigen::VectorXd a_sim = (world.state().joint_velocity - v) / world.timeStep();
    ASSERT_EQ(model.joint_names[0], world.jointNames()[0]);
    const Eigen::VectorXd a_model =
        crba(model, data, q).ldlt().solve(tau - nonLinearEffects(model, data, q, v));
    EXPECT_LT((a_sim - a_model).norm(), 0.01 * a_model.norm())
        << "sim " << a_sim.transpose() << " model " << a_model.transpose();
  }
}

TEST(SimSetup, AMissingMeshPackageIsAnErrorNamingTheLinkAndTheUri) {
  try {
    describeUrdf(dataPath("mesh_link.urdf"), true);
    FAIL() << "a mesh in a package that does not exist was accepted";
  } catch (const SimUrdfError& e) {
    EXPECT_THAT(e.what(), HasSubstr("mesh_link.urdf"));
    EXPECT_THAT(e.what(), HasSubstr("link meshy"));
    EXPECT_THAT(e.what(), HasSubstr("package://nowhere/part.stl"));
    EXPECT_THAT(e.what(), HasSubstr("no directory nowhere"));
  }
  EXPECT_THROW(describeUrdf(dataPath("no_such_robot.urdf"), true), SimUrdfError);
}

TEST(SimSetup, LoadsTheDeployedScene) {
  const SimSettings s = loadSimSettings(sim_test::projectPath("deploy/sim.yaml"));
  EXPECT_EQ(s.rate_hz, 1000.0);
  EXPECT_EQ(s.base_type, BaseType::kFloating);
  EXPECT_EQ(s.foot_links.size(), 4u);
  EXPECT_EQ(s.self_collision_exclude.size(), 4u);
  EXPECT_EQ(s.linear_damping, 0.0);
  EXPECT_TRUE(s.block_enabled);
  EXPECT_EQ(s.block.contact_stiffness, 3.0e4);
  ASSERT_EQ(s.static_boxes.size(), 1u);
  EXPECT_EQ(s.static_boxes[0].name, "back_wall");
  EXPECT_EQ(s.static_boxes[0].size, Eigen::Vector3d(0.1, 4.0, 1.0));
}

std::string errorOf(const std::string& yaml) {
  try {
    simSettingsFromString(yaml, "scene.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SimSetup, ConfigErrorsNameTheFileAndTheKey) {
  EXPECT_EQ(errorOf("physics:\n  rate_hz: 5000\n"),
            "scene.yaml: physics.rate_hz must be in [100, 4000] Hz (got 5000)");
  EXPECT_THAT(errorOf("physics:\n  rate: 1000\n"), HasSubstr("unknown key physics.rate"));
  EXPECT_EQ(errorOf("static_boxes:\n  wall:\n    position: [1, 0, 0]\n"),
            "scene.yaml: missing key static_boxes.wall.size");
  EXPECT_THAT(errorOf("physics:\n  self_collision_exclude: [\"base\"]\n"),
              HasSubstr("physics.self_collision_exclude entries must be two link names"));
  EXPECT_THAT(errorOf("robot:\n  base: wheeled\n"),
              HasSubstr("robot.base must be floating or fixed (got wheeled)"));
  EXPECT_THAT(errorOf("block:\n  size: [0.1, -0.2, 0.3]\n"), HasSubstr("block.size"));
}

TEST(SimSetup, UnknownLinksInTheSceneAreErrors) {
  SimSettings settings = sim_test::armSettings();
  settings.self_collision_exclude = {{"arm_link2", "LF_THIGH"}};
  try {
    SimWorld world(settings);
    FAIL() << "an unknown link was accepted";
  } catch (const SimUrdfError& e) {
    EXPECT_THAT(e.what(), HasSubstr("LF_THIGH is not a link of"));
  }
}

// The three views show the robot: the side view's leg and base colours cover a good part of the
// picture, and the block (ahead of the robot) appears in the top view's right half.
TEST(SimSetup, SnapshotDrawsTheRobotAndTheBlock) {
  SimSettings settings = sim_test::quadrupedSettings();
  settings.block_enabled = true;
  sim_test::Rig rig(settings);
  const std::string path =
      (std::filesystem::temp_directory_path() / "tether_sim_snapshot_test.png").string();
  SnapshotOptions options;
  options.view_size_px = 320;
  saveSnapshot(rig.world, path, options);
  const cv::Mat image = cv::imread(path);
  std::filesystem::remove(path);
  ASSERT_EQ(image.cols, 3 * 320);
  ASSERT_EQ(image.rows, 320);
  const auto count = [&](int view, const cv::Vec3b& bgr) {
    int n = 0;
    for (int y = 0; y < 320; ++y) {
      for (int x = view * 320; x < (view + 1) * 320; ++x) n += image.at<cv::Vec3b>(y, x) == bgr;
    }
    return n;
  };
  const cv::Vec3b leg(40, 140, 230), base(110, 100, 90), block(60, 110, 170);
  EXPECT_GT(count(0, leg), 500);
  EXPECT_GT(count(0, base), 1000);
  EXPECT_GT(count(2, block), 500);
  int block_right = 0;
  for (int y = 0; y < 320; ++y) {
    for (int x = 2 * 320 + 160; x < 3 * 320; ++x) block_right += image.at<cv::Vec3b>(y, x) == block;
  }
  EXPECT_EQ(block_right, count(2, block));
}

}  // namespace
}  // namespace tether
