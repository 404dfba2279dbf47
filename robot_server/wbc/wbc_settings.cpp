#include "robot_server/wbc/wbc_settings.hpp"

namespace tether {
namespace {

using Field = SettingsField<WbcSettings>;
using S = WbcSettings;

constexpr Bound kNonNegative = Bound::nonNegative();
constexpr Bound kPositive = Bound::positive();

constexpr Field kFields[] = {
    {"rate_hz", &S::rate_hz, Bound::within(50.0, 1000.0, "must be within [50, 1000] Hz")},
    {"base_kp", &S::base_kp, kNonNegative},
    {"base_kd", &S::base_kd, kNonNegative},
    {"joint_kp", &S::joint_kp, kNonNegative},
    {"joint_kd", &S::joint_kd, kNonNegative},
    {"ee_kp", &S::ee_kp, kNonNegative},
    {"ee_kd", &S::ee_kd, kNonNegative},
    {"swing_kp", &S::swing_kp, kNonNegative},
    {"swing_kd", &S::swing_kd, kNonNegative},
    {"base_weight", &S::base_weight, kNonNegative},
    {"joint_weight", &S::joint_weight, kNonNegative},
    {"ee_weight", &S::ee_weight, kNonNegative},
    {"swing_weight", &S::swing_weight, kNonNegative},
    {"force_weight", &S::force_weight, kNonNegative},
    {"regularization", &S::regularization, kPositive},
    {"min_normal_force", &S::min_normal_force, kNonNegative},
    {"torque_limit_fraction", &S::torque_limit_fraction,
     Bound{0.0, true, 1.0, false, "must be within (0, 1]"}},
    {"drive_kp_per_effort", &S::drive_kp_per_effort, kNonNegative},
    {"drive_kd_per_effort", &S::drive_kd_per_effort, kNonNegative},
    {"drive_rate_hz", &S::drive_rate_hz, kPositive},
    {"damping_kd_per_effort", &S::damping_kd_per_effort, kNonNegative},
    {"qp_max_iterations", &S::qp_max_iterations, Bound::atLeast(1.0, "must be >= 1")},
    {"stance_foot_kd", &S::stance_foot_kd, kNonNegative},
    {"external_wrench", &S::external_wrench},
    {"external_wrench_cutoff_hz", &S::external_wrench_cutoff_hz, kPositive},
    {"external_force_limit", &S::external_force_limit, kNonNegative},
    {"external_torque_limit", &S::external_torque_limit, kNonNegative},
};

constexpr SettingsTable<WbcSettings> kTable{"wbc.", kFields};

}  // namespace

const SettingsTable<WbcSettings>& WbcSettings::table() {
  return kTable;
}

void WbcSettings::validate() const {
  checkFields(kTable, *this);
  if (stance_foot_kd / rate_hz > 1.0) {
    // A stance foot's velocity goes (1 - k dt) v per tick: beyond k dt = 1 it overshoots.
    throw std::invalid_argument("wbc.stance_foot_kd must be <= wbc.rate_hz (got " +
                                describeSetting(stance_foot_kd) + " at " +
                                describeSetting(rate_hz) + " Hz)");
  }
}

}  // namespace tether
