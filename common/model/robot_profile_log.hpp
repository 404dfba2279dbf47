#pragma once
// One summary line of a robot profile and one line per inferred key, so that whoever starts a
// process sees which robot it runs and what Tether assumed about it.

#include <string>

#include "common/model/robot_profile.hpp"

namespace tether {

/// "robot 'x' (URDF, profile P | no profile): floating base, 4 feet (a, b, c, d), end effector
/// 'ee', F/T sensor 'ft' | no F/T sensor".
std::string describeRobotProfile(const RobotProfile& profile);

/// Logs describeRobotProfile and every inferred key at info level, each line prefixed by who.
void logRobotProfile(const std::string& who, const RobotProfile& profile);

}  // namespace tether
