#include "robot_server/server/safety_settings.hpp"

#include <cmath>
#include <stdexcept>

namespace tether {

StopBehaviour parseStopBehaviour(const std::string& name) {
  if (name == "safe") return StopBehaviour::kSafe;
  if (name == "damping") return StopBehaviour::kDamping;
  throw std::invalid_argument("must be one of safe, damping (got '" + name + "')");
}

namespace {

using S = SafetySettings;

constexpr SettingsField<SafetySettings> kFields[] = {
    {"target_deadline_s", &S::target_deadline_s, Bound::positive()},
    {"target_max_age_s", &S::target_max_age_s, Bound::positive()},
    {"hold_decay_s", &S::hold_decay_s, Bound::nonNegative()},
    {"resume_blend_s", &S::resume_blend_s, Bound::nonNegative()},
    {"max_target_speed", &S::max_target_speed, Bound::positive()},
    {"workspace_min_robot", &S::workspace_min_robot},
    {"workspace_max_robot", &S::workspace_max_robot},
    {"max_orientation_angle_rad", &S::max_orientation_angle_rad,
     Bound::within(0.0, M_PI, "must be within [0, pi] rad")},
    {"max_target_angular_speed", &S::max_target_angular_speed, Bound::positive()},
    {"obstacle_enabled", &S::obstacle_enabled},
    {"obstacle_min_world", &S::obstacle_min_world},
    {"obstacle_max_world", &S::obstacle_max_world},
    {"obstacle_margin_m", &S::obstacle_margin_m,
     Bound::within(0.0, 1.0, "must be within [0, 1] m")},
    {"state_timeout_s", &S::state_timeout_s, Bound::positive()},
    {"log_interval_s", &S::log_interval_s, Bound::positive()},
    {"lower_after_s", &S::lower_after_s, Bound::nonNegative()},
    {"rest_height_fraction", &S::rest_height_fraction,
     Bound::within(0.3, 1.0, "must be within [0.3, 1]")},
    {"rest_speed", &S::rest_speed, Bound::within(0.001, 0.2, "must be within [0.001, 0.2] m/s")},
};

constexpr SettingsTable<SafetySettings> kTable{"safety.", kFields};

}  // namespace

const SettingsTable<SafetySettings>& SafetySettings::table() {
  return kTable;
}

void SafetySettings::validate() const {
  checkFields(kTable, *this);
  if ((workspace_min_robot.array() >= workspace_max_robot.array()).any()) {
    throw std::invalid_argument(
        "safety.workspace_max_robot must exceed workspace_min_robot component-wise (got " +
        describeSetting(workspace_max_robot) + " against " + describeSetting(workspace_min_robot) +
        ")");
  }
  if (obstacle_enabled && (obstacle_min_world.array() >= obstacle_max_world.array()).any()) {
    throw std::invalid_argument(
        "safety.obstacle_max_world must exceed obstacle_min_world component-wise (got " +
        describeSetting(obstacle_max_world) + " against " + describeSetting(obstacle_min_world) +
        ")");
  }
}

}  // namespace tether
