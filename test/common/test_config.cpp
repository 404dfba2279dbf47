#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "common/config.hpp"

namespace tether {
namespace {

// A settings struct the way Tether's components read theirs.
struct MpcSettings {
  double horizon = 0.0;
  int iterations = 1;
  bool warm_start = true;
  std::string solver;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  std::vector<double> weights;
};

MpcSettings readMpc(const ConfigFile& file) {
  const ConfigNode mpc = file.root().child("mpc");
  MpcSettings s;
  s.horizon = mpc.get<double>("horizon", positive, "must be > 0");
  s.iterations = mpc.getOr<int>(
      "iterations", 1, [](int n) { return n >= 1; }, "must be >= 1");
  s.warm_start = mpc.getOr<bool>("warm_start", true);
  s.solver = mpc.get<std::string>("solver");
  s.gravity = mpc.getOr<Eigen::Vector3d>("gravity", Eigen::Vector3d(0, 0, -9.81));
  s.weights = mpc.getOr<std::vector<double>>("weights", {});
  file.finish();
  return s;
}

std::string errorOf(const std::string& yaml) {
  try {
    readMpc(ConfigFile::fromString(yaml, "deploy/robot.yaml"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Config, ReadsTypedSettings) {
  const MpcSettings s = readMpc(ConfigFile::fromString(
      "mpc:\n  horizon: 1.0\n  iterations: 3\n  warm_start: false\n  solver: slq\n"
      "  gravity: [0, 0, -9.5]\n  weights: [1, 2.5]\n",
      "deploy/robot.yaml"));
  EXPECT_EQ(s.horizon, 1.0);
  EXPECT_EQ(s.iterations, 3);
  EXPECT_FALSE(s.warm_start);
  EXPECT_EQ(s.solver, "slq");
  EXPECT_EQ(s.gravity, Eigen::Vector3d(0, 0, -9.5));
  EXPECT_EQ(s.weights, (std::vector<double>{1.0, 2.5}));
}

TEST(Config, DefaultsApplyOnlyToOptionalKeys) {
  const MpcSettings s =
      readMpc(ConfigFile::fromString("mpc: {horizon: 2, solver: ilqr}", "x.yaml"));
  EXPECT_EQ(s.iterations, 1);
  EXPECT_TRUE(s.warm_start);
  EXPECT_EQ(s.gravity, Eigen::Vector3d(0, 0, -9.81));
}

TEST(Config, ValueOutOfRange) {
  EXPECT_EQ(errorOf("mpc:\n  horizon: -1\n  solver: slq\n"),
            "deploy/robot.yaml: mpc.horizon must be > 0 (got -1)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  iterations: 0\n  solver: slq\n"),
            "deploy/robot.yaml: mpc.iterations must be >= 1 (got 0)");
}

TEST(Config, MissingKey) {
  EXPECT_EQ(errorOf("mpc:\n  solver: slq\n"), "deploy/robot.yaml: missing key mpc.horizon");
  EXPECT_EQ(errorOf("wbc: {}\n"), "deploy/robot.yaml: missing key mpc");
}

TEST(Config, WrongType) {
  EXPECT_EQ(errorOf("mpc:\n  horizon: one second\n  solver: slq\n"),
            "deploy/robot.yaml: mpc.horizon must be a finite number (got one second)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: .nan\n  solver: slq\n"),
            "deploy/robot.yaml: mpc.horizon must be a finite number (got .nan)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  iterations: 2.5\n  solver: slq\n"),
            "deploy/robot.yaml: mpc.iterations must be an integer (got 2.5)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  warm_start: maybe\n  solver: slq\n"),
            "deploy/robot.yaml: mpc.warm_start must be true or false (got maybe)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  solver: [slq]\n"),
            "deploy/robot.yaml: mpc.solver must be a string (got a list)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  solver: slq\n  gravity: [0, 0]\n"),
            "deploy/robot.yaml: mpc.gravity must be a list of 3 numbers (got 2)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  solver: slq\n  weights: [1, x]\n"),
            "deploy/robot.yaml: mpc.weights[1] must be a finite number (got x)");
  EXPECT_EQ(errorOf("mpc: 3\n"), "deploy/robot.yaml: mpc must be a map of settings (got 3)");
}

TEST(Config, UnknownKeysAreErrors) {
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  solver: slq\n  horizn: 2\n"),
            "deploy/robot.yaml: unknown key mpc.horizn (line 4)");
  EXPECT_EQ(errorOf("mpc:\n  horizon: 1\n  solver: slq\nwbc:\n  rate: 400\n"),
            "deploy/robot.yaml: unknown key wbc (line 4)");
}

TEST(Config, FileErrors) {
  try {
    ConfigFile::load("/nonexistent/robot.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/robot.yaml: cannot open the configuration file");
  }
  try {
    ConfigFile::fromString("mpc:\n  horizon: [1,\n", "bad.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bad.yaml:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
  try {
    ConfigFile::fromString("- a\n- b\n", "list.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "list.yaml: the top level must be a map of settings");
  }
}

TEST(Config, LoadsFromDisk) {
  const std::string path = ::testing::TempDir() + "tether_config_test.yaml";
  std::ofstream(path) << "mpc:\n  horizon: 0.5\n  solver: slq\n";
  EXPECT_EQ(readMpc(ConfigFile::load(path)).horizon, 0.5);
}

}  // namespace
}  // namespace tether
