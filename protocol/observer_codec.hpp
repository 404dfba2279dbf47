#pragma once
// The codec of the observer streams (read-only views for people and tools, protocol/streams.hpp):
// tether_RobotObservation (what the robot server estimates and asks of its WBC) and
// tether_OperatorRendered (what the operator station renders), each checked once with the field
// that was wrong named, and an observation as the measured state a viewer draws. Nothing here
// allocates.

#include <optional>

#include "protocol/content_check.hpp"
#include "protocol/idl/tether.h"
#include "protocol/robot_samples.hpp"
#include "protocol/validation.hpp"

namespace tether {

// ---- RobotObservation ----

/// num_joints <= tether_MAX_JOINTS, a known server mode, the used joint entries within limits,
/// the base pose (a unit quaternion) and twist, the end effector, its reference and the applied
/// target finite.
std::optional<ContentError> check(const tether_RobotObservation& m, const RobotStateLimits& limits);
/// Checks m and, when it passes, fills out with what the server estimated: seq and stamp, the
/// joints' positions and velocities, the base pose and twist; no torques (zero), contacts or
/// wrench. out is untouched when m fails.
std::optional<ContentError> decodeState(const tether_RobotObservation& m,
                                        const RobotStateLimits& limits, RobotStateSample& out);
/// "running", "hold", "posture hold", "damping", "safe stop", "no robot state".
const char* observedModeName(tether_ServerMode mode);

// ---- OperatorRendered ----

/// The forces and torques finite, each force within max_force_n and each torque within
/// max_torque_nm.
std::optional<ContentError> check(const tether_OperatorRendered& m, double max_force_n = 1e4,
                                  double max_torque_nm = 1e4);

}  // namespace tether
