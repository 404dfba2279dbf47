// The URDF loader's errors (exact messages) and the shipped robot descriptions' physics.

#include <sys/wait.h>

#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "common/model/dynamics.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "test/model/model_test_util.hpp"

namespace tether {
namespace {

std::string loadError(const std::string& path) {
  try {
    RobotModel::fromUrdf(path, BaseType::kFixed);
  } catch (const UrdfError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(UrdfLoader, MissingFile) {
  const std::string path = test::testData("does_not_exist.urdf");
  EXPECT_EQ(loadError(path), path + ": no such file");
}

TEST(UrdfLoader, MalformedXml) {
  const std::string path = test::testData("malformed.urdf");
  EXPECT_EQ(loadError(path), path + ": malformed XML at line 6, column 3: Error reading end tag.");
}

TEST(UrdfLoader, RevoluteJointWithoutLimit) {
  const std::string path = test::testData("joint_without_limit.urdf");
  EXPECT_EQ(loadError(path), path + ": joint 'knee_LF': revolute joint has no <limit>");
}

TEST(UrdfLoader, NominalPositionOutsideTheLimits) {
  const std::string path = test::testData("bad_nominal.urdf");
  EXPECT_EQ(loadError(path),
            path + ": <tether:nominal>: joint 'knee': position 1.5 is outside its limits [-1, 1]");
}

TEST(UrdfLoader, DoublePendulumTreeAndFrames) {
  const RobotModel model =
      RobotModel::fromUrdf(test::testData("double_pendulum.urdf"), BaseType::kFixed);
  EXPECT_EQ(model.nq, 2);
  EXPECT_EQ(model.numFrames(), 4);
  EXPECT_EQ(model.frames[model.frameIndex("world")].body, -1);
  EXPECT_EQ(model.frames[model.frameIndex("tip")].body, 1);
  EXPECT_NEAR(model.frames[model.frameIndex("tip")].placement.translation.z(), -0.4, 1e-15);
  EXPECT_TRUE(std::isinf(model.joint_limits[1].upper));  // continuous elbow
  EXPECT_NEAR(model.totalMass(), 3.0, 1e-15);
  EXPECT_THROW(model.frameIndex("nope"), std::out_of_range);
}

Eigen::Matrix3d rpyToRotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(UrdfLoader, MergesRotatedFixedChildrenIntoTheirBody) {
  // The hinge's inertia about its axis, from the file's numbers composed by hand in the joint
  // frame: sum over parts of a^T R I R^T a + m |a x c|^2.
  const RobotModel model =
      RobotModel::fromUrdf(test::testData("rotated_fixed_child.urdf"), BaseType::kFixed);
  ASSERT_EQ(model.nq, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 1, 0).normalized();
  const Eigen::Matrix3d R_arm = rpyToRotation(0, 0.7, 0);
  const Eigen::Matrix3d R_fixed = rpyToRotation(0.3, -0.4, 1.1);
  const Eigen::Matrix3d R_payload = R_fixed * rpyToRotation(0.2, 0.1, -0.5);
  const Eigen::Vector3d c_arm(0.2, 0, 0);
  const Eigen::Vector3d c_payload =
      Eigen::Vector3d(0.4, 0.1, -0.05) + R_fixed * Eigen::Vector3d(0.05, 0.02, 0.01);
  Eigen::Matrix3d I_arm = Eigen::Vector3d(0.01, 0.02, 0.025).asDiagonal();
  Eigen::Matrix3d I_payload;
  I_payload << 0.01, 0.001, 0, 0.001, 0.02, 0, 0, 0, 0.03;
  const double expected = axis.dot(R_arm * I_arm * R_arm.transpose() * axis) +
                          1.0 * axis.cross(c_arm).squaredNorm() +
                          axis.dot(R_payload * I_payload * R_payload.transpose() * axis) +
                          2.0 * axis.cross(c_payload).squaredNorm();
  RobotData data(model);
  std::mt19937 rng(61);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = test::randomVector(1, 3.0, rng);
    EXPECT_NEAR(crba(model, data, q)(0, 0), expected, 1e-14);
  }
  EXPECT_NEAR(model.inertia[0].mass, 3.0, 1e-15);
  EXPECT_LT((model.inertia[0].com - (1.0 * c_arm + 2.0 * c_payload) / 3.0).norm(), 1e-15);
  const Frame& payload = model.frames[model.frameIndex("payload")];
  EXPECT_LT((payload.placement.rotation - R_fixed).norm(), 1e-15);
}

TEST(QuadrupedDescription, CoordinatesAndNominalStance) {
  const RobotModel model = RobotModel::fromUrdf(test::quadrupedUrdf(), BaseType::kFloating);
  ASSERT_EQ(model.nq, 6 + 12 + 6);
  EXPECT_EQ(model.joint_names.front(), "LF_HAA");
  EXPECT_EQ(model.joint_names.back(), "arm_joint6");
  EXPECT_GT(model.totalMass(), 45.0);
  EXPECT_LT(model.totalMass(), 55.0);
  RobotData data(model);
  const Eigen::VectorXd& q = model.nominal_configuration;
  EXPECT_NEAR(q(2), 0.5, 0.03);
  forwardKinematics(model, data, q);
  updateFramePlacements(model, data);
  for (const char* foot : {"LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"}) {
    // The foot frame is the centre of a 2 cm sphere whose bottom touches z = 0.
    EXPECT_NEAR(data.frame_placement[model.frameIndex(foot)].translation.z(), 0.02, 1e-5) << foot;
  }
  const Eigen::Vector3d base = data.frame_placement[model.frameIndex("base")].translation;
  EXPECT_LT((base - q.head<3>()).norm(), 1e-15);
  // The arm reaches about 0.8 m from the shoulder (arm_joint2) when stretched.
  Eigen::VectorXd q_stretched = q;
  q_stretched.tail<6>().setZero();
  forwardKinematics(model, data, q_stretched);
  updateFramePlacements(model, data);
  const double reach = (data.frame_placement[model.frameIndex("ee")].translation -
                        data.frame_placement[model.frameIndex("arm_link2")].translation)
                           .norm();
  EXPECT_NEAR(reach, 0.8, 0.02);
  for (const char* frame : {"ft_sensor", "ee", "lidar_cage", "arm_base"}) {
    EXPECT_GE(model.findFrame(frame), 0) << frame;
  }
}

/// Every link: plausible mass properties and a primitive collision shape (Bullet needs them).
void expectPhysicalLinks(const std::string& path, double arm_mass_min, double arm_mass_max) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(path);
  ASSERT_TRUE(urdf);
  std::vector<urdf::LinkSharedPtr> links;
  urdf->getLinks(links);
  double arm_mass = 0.0;
  for (const urdf::LinkSharedPtr& link : links) {
    ASSERT_TRUE(link->inertial) << link->name;
    const urdf::Inertial& in = *link->inertial;
    EXPECT_GT(in.mass, 0.0) << link->name;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Vector3d principal =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    EXPECT_GT(principal.minCoeff(), 0.0) << link->name;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(principal(i), principal((i + 1) % 3) + principal((i + 2) % 3) + 1e-12)
          << link->name << ": triangle inequality";
    }
    ASSERT_FALSE(link->collision_array.empty()) << link->name;
    for (const urdf::CollisionSharedPtr& collision : link->collision_array) {
      const int type = collision->geometry->type;
      EXPECT_TRUE(type == urdf::Geometry::BOX || type == urdf::Geometry::CYLINDER ||
                  type == urdf::Geometry::SPHERE)
          << link->name;
    }
    if (link->name.rfind("arm_", 0) == 0 || link->name == "ft_sensor" || link->name == "tool" ||
        link->name == "ee") {
      arm_mass += in.mass;
    }
  }
  EXPECT_GT(arm_mass, arm_mass_min);
  EXPECT_LT(arm_mass, arm_mass_max);
  std::map<std::string, urdf::JointSharedPtr> joints = urdf->joints_;
  for (const auto& [name, joint] : joints) {
    if (joint->type != urdf::Joint::REVOLUTE) continue;
    EXPECT_LT(joint->limits->lower, joint->limits->upper) << name;
    EXPECT_GT(joint->limits->velocity, 1.0) << name;
    EXPECT_LT(joint->limits->velocity, 20.0) << name;
    EXPECT_GT(joint->limits->effort, 5.0) << name;
    EXPECT_LT(joint->limits->effort, 200.0) << name;
  }
}

TEST(QuadrupedDescription, LinksArePhysical) {
  expectPhysicalLinks(test::quadrupedUrdf(), 5.0, 7.0);
}

TEST(ArmDescription, LinksArePhysicalAndTheArmMatchesTheQuadrupeds) {
  expectPhysicalLinks(test::armUrdf(), 5.0, 7.0);
  const RobotModel arm = RobotModel::fromUrdf(test::armUrdf(), BaseType::kFixed);
  const RobotModel quadruped = RobotModel::fromUrdf(test::quadrupedUrdf(), BaseType::kFloating);
  ASSERT_EQ(arm.nq, 6);
  for (int j = 0; j < 6; ++j) {
    EXPECT_EQ(arm.joint_names[j], quadruped.joint_names[12 + j]);
    EXPECT_EQ(arm.joint_limits[j].effort, quadruped.joint_limits[12 + j].effort);
    EXPECT_NEAR(arm.inertia[j].mass, quadruped.inertia[6 + 12 + j].mass, 1e-12);
  }
}

/// Runs model_info and returns its exit code, its output in *output (stdout and stderr).
int runModelInfo(const std::string& arguments, std::string* output) {
  const std::string command = std::string(MODEL_INFO_EXE) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  output->clear();
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr) *output += buffer;
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ModelInfo, PrintsBothDescriptions) {
  std::string out;
  ASSERT_EQ(runModelInfo("--urdf " + test::quadrupedUrdf() + " --base floating", &out), 0) << out;
  EXPECT_NE(out.find("\"nq\":24"), std::string::npos);
  EXPECT_NE(out.find("\"ee\":{\"position\":"), std::string::npos);
  EXPECT_NE(out.find("\"centroidal_momentum_matrix\":[["), std::string::npos);
  ASSERT_EQ(runModelInfo("--urdf " + test::armUrdf() + " --base fixed --v 0,1,0,0,0,0", &out), 0)
      << out;
  EXPECT_NE(out.find("\"v\":[0,1,0,0,0,0]"), std::string::npos);
}

TEST(ModelInfo, BadInputIsOneLineAndExitCodeTwo) {
  const std::string arm = " --urdf " + test::armUrdf() + " --base fixed";
  const std::string missing = test::testData("does_not_exist.urdf");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {arm + " --q 1,2,3", "model_info: --q has 3 values, the model has nq = 6\n"},
      {arm + " --v 0,0,0,0,0,zero", "model_info: --v: 'zero' is not a finite number\n"},
      {"--urdf " + missing + " --base fixed", "model_info: " + missing + ": no such file\n"},
      {"--urdf " + test::armUrdf() + " --base wobbly",
       "model_info: --base: wobbly not in {fixed,floating}\n"}};
  for (const auto& [arguments, expected] : cases) {
    std::string out;
    EXPECT_EQ(runModelInfo(arguments, &out), 2) << arguments;
    EXPECT_EQ(out, expected) << arguments;
  }
}

}  // namespace
}  // namespace tether
