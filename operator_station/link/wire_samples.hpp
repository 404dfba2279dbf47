#pragma once
// The operator link's samples to and from Tether's wire types, shared by every OperatorLink that
// carries them (DDS, the experiments' in-process link).

#include "common/clock.hpp"
#include "operator_station/link/operator_link.hpp"
#include "protocol/idl/tether.h"

namespace tether {

/// The target as a TeleopTarget in F_w, its orientation and acceleration when it has them.
void toWire(const TargetCommand& target, tether_TeleopTarget& out);
/// What the device rendered as an OperatorRendered (the observer stream).
void toWire(const RenderedForce& rendered, tether_OperatorRendered& out);
/// A received wrench, stamped with the operator clock's time of reception.
WrenchSample wrenchSampleFromWire(const tether_WrenchFeedback& m, TimeNs received);
/// The robot's base pose and end-effector pose from a received status.
RobotPoseSample robotPoseFromWire(const tether_RobotStatus& m, TimeNs received);

}  // namespace tether
