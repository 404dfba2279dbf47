#include "common/model/robot_profile_log.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace tether {

std::string describeRobotProfile(const RobotProfile& p) {
  std::string feet;
  for (const std::string& f : p.feet) feet += (feet.empty() ? "" : ", ") + f;
  return fmt::format(
      "robot '{}' ({}, {}): {} base{}, end effector '{}', {}", p.robot_name, p.urdf_path,
      p.profile_path.empty() ? std::string("no profile") : "profile " + p.profile_path,
      p.floating() ? "floating" : "fixed",
      p.floating() ? fmt::format(", {} feet ({})", p.feet.size(), feet) : std::string(),
      p.end_effector,
      p.ft_sensor ? fmt::format("F/T sensor '{}'", *p.ft_sensor) : std::string("no F/T sensor"));
}

void logRobotProfile(const std::string& who, const RobotProfile& profile) {
  spdlog::info("{}: {}", who, describeRobotProfile(profile));
  for (const std::string& line : profile.inferred) spdlog::info("{}: inferred {}", who, line);
}

}  // namespace tether
