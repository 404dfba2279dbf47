// One table of {key, member, bound} read by the loader and checked by validate(): both reject the
// same values, the loader naming file, key and value, validate() the key and value.

#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "common/settings_table.hpp"

namespace tether {
namespace {

struct LoopSettings {
  double rate_hz = 400.0;
  double fraction = 1.0;
  int iterations = 10;
  bool enabled = false;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();
  double kd = 0.0;

  static const SettingsTable<LoopSettings>& table();
  void validate() const {
    checkFields(table(), *this);
    if (kd > rate_hz) {
      throw std::invalid_argument("loop.kd must be <= loop.rate_hz (got " + describeSetting(kd) +
                                  ")");
    }
  }
};

constexpr SettingsField<LoopSettings> kFields[] = {
    {"rate_hz", &LoopSettings::rate_hz,
     Bound::within(50.0, 1000.0, "must be within [50, 1000] Hz")},
    {"fraction", &LoopSettings::fraction, Bound{0.0, true, 1.0, false, "must be within (0, 1]"}},
    {"iterations", &LoopSettings::iterations, Bound::atLeast(1.0, "must be >= 1")},
    {"enabled", &LoopSettings::enabled},
    {"size", &LoopSettings::size, Bound::positive()},
    {"kd", &LoopSettings::kd, Bound::nonNegative()},
};
constexpr SettingsTable<LoopSettings> kTable{"loop.", kFields};

const SettingsTable<LoopSettings>& LoopSettings::table() {
  return kTable;
}

/// The loader's error for yaml (the loop map), "" when it loads.
std::string loadError(const std::string& yaml, LoopSettings* out = nullptr) {
  try {
    const ConfigFile file = ConfigFile::fromString(yaml, "robot.yaml");
    LoopSettings s;
    readValidated(file.root().childOr("loop"), LoopSettings::table(), s);
    file.finish();
    if (out) *out = s;
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string validateError(const LoopSettings& s) {
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SettingsTable, LoaderReadsEveryKeyAndKeepsDefaultsOfAbsentOnes) {
  LoopSettings s;
  ASSERT_EQ(loadError("loop: {rate_hz: 500, iterations: 3, enabled: true, size: [1, 2, 3]}", &s),
            "");
  EXPECT_EQ(s.rate_hz, 500.0);
  EXPECT_EQ(s.iterations, 3);
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.size, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.fraction, 1.0);  // absent: the default
  EXPECT_EQ(loadError("loop: {rate: 500}"), "robot.yaml: unknown key loop.rate (line 1)");
}

TEST(SettingsTable, LoaderAndValidateRejectTheSameValues) {
  EXPECT_EQ(loadError("loop: {rate_hz: 10}"),
            "robot.yaml: loop.rate_hz must be within [50, 1000] Hz (got 10)");
  LoopSettings s;
  s.rate_hz = 10.0;
  EXPECT_EQ(validateError(s), "loop.rate_hz must be within [50, 1000] Hz (got 10)");

  EXPECT_EQ(loadError("loop: {fraction: 0}"),
            "robot.yaml: loop.fraction must be within (0, 1] (got 0)");
  s = LoopSettings{};
  s.fraction = 0.0;
  EXPECT_EQ(validateError(s), "loop.fraction must be within (0, 1] (got 0)");
  s.fraction = 1.0;
  EXPECT_EQ(validateError(s), "");  // the closed end

  EXPECT_EQ(loadError("loop: {iterations: 0}"), "robot.yaml: loop.iterations must be >= 1 (got 0)");
  s.iterations = 0;
  EXPECT_EQ(validateError(s), "loop.iterations must be >= 1 (got 0)");

  EXPECT_EQ(loadError("loop: {size: [1, 0, 1]}"), "robot.yaml: loop.size must be > 0 (got a list)");
  s = LoopSettings{};
  s.size.y() = 0.0;
  EXPECT_EQ(validateError(s), "loop.size must be > 0 (got [1, 0, 1])");
}

TEST(SettingsTable, ValidateRejectsWhatNoFileCanHold) {
  LoopSettings s;
  s.kd = std::numeric_limits<double>::infinity();  // admitted by >= 0, not finite
  EXPECT_EQ(validateError(s), "loop.kd must be >= 0 (got inf)");
  s.kd = 0.1;
  EXPECT_EQ(validateError(s), "");
}

TEST(SettingsTable, CrossFieldChecksAfterTheTableNameTheFile) {
  EXPECT_EQ(loadError("loop: {rate_hz: 100, kd: 150}"),
            "robot.yaml: loop.kd must be <= loop.rate_hz (got 150)");
}

TEST(SettingsTable, ValuesAreQuotedAsTheyReadBack) {
  EXPECT_EQ(describeSetting(0.1), "0.1");
  EXPECT_EQ(describeSetting(1e-6), "1e-06");
  EXPECT_EQ(describeSetting(-3), "-3");
  EXPECT_EQ(describeSetting(Eigen::Vector3d(0.5, -1.0, 2.0)), "[0.5, -1, 2]");
}

}  // namespace
}  // namespace tether
