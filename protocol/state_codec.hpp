#pragma once
// The codec of the robot's streams: tether_RobotState <-> RobotStateSample and
// tether_JointCommand <-> JointCommandSample, each wire sample checked once (finite numbers,
// bounds, joint count) with the field that was wrong named; and the one decoder from a measured
// state to the model's coordinates q, v (a floating base as position plus ZYX Euler angles).
// Nothing here allocates.

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "protocol/content_check.hpp"
#include "protocol/idl/tether.h"
#include "protocol/robot_samples.hpp"
#include "protocol/validation.hpp"

namespace tether {

// ---- RobotState ----

/// The content checks of a wire state: num_joints <= tether_MAX_JOINTS, the used joint entries,
/// the base pose and twist and the F/T wrench finite, the joints within limits, the base
/// orientation a unit quaternion.
std::optional<ContentError> check(const tether_RobotState& m, const RobotStateLimits& limits);
/// Checks m and, when it passes, fills out from it; out is untouched otherwise.
std::optional<ContentError> decode(const tether_RobotState& m, const RobotStateLimits& limits,
                                   RobotStateSample& out);
/// Fills out from a sample already checked (on arrival: protocol/arrival_filter.hpp).
void decodeChecked(const tether_RobotState& m, RobotStateSample& out);
/// Every field of out; the joint arrays' entries past the sample's joints are left as they were.
void encode(const RobotStateSample& s, tether_RobotState& out);

// ---- JointCommand ----

std::optional<ContentError> check(const tether_JointCommand& m, const JointCommandLimits& limits);
/// The same checks on a command that has not been on the wire (an in-process robot's).
std::optional<ContentError> check(const JointCommandSample& c, const JointCommandLimits& limits);
std::optional<ContentError> decode(const tether_JointCommand& m, const JointCommandLimits& limits,
                                   JointCommandSample& out);
void decodeChecked(const tether_JointCommand& m, JointCommandSample& out);
void encode(const JointCommandSample& c, tether_JointCommand& out);

// ---- the model's coordinates ----

using BaseCoordinates = Eigen::Matrix<double, 6, 1>;
/// A floating base's coordinates: position, then ZYX Euler angles (yaw, pitch, roll) with yaw and
/// roll in (-pi, pi], pitch in [-pi/2, pi/2].
BaseCoordinates floatingBaseCoordinates(const Eigen::Vector3d& position,
                                        const Eigen::Matrix3d& rotation);
/// The same from a measured quaternion (normalized first).
BaseCoordinates floatingBaseCoordinates(const Eigen::Vector3d& position,
                                        const Eigen::Quaterniond& orientation);
/// The yaw angle continued from the previous one: previous + (yaw - previous) wrapped into
/// (-pi, pi], so that a base turning past +-pi keeps a continuous yaw.
double unwrapYaw(double yaw, double previous);

/// The model configuration of a measured state: the floating base's coordinates (num_base_dofs 6;
/// yaw in (-pi, pi], see unwrapYaw) and the joints after them. q has the model's nq entries.
void modelConfiguration(const RobotStateSample& s, int num_base_dofs,
                        Eigen::Ref<Eigen::VectorXd> q);
/// The model velocity at configuration q (as modelConfiguration gave it, its yaw unwrapped or
/// not): the base's linear velocity, its Euler-angle rates from the angular velocity, the joints'.
void modelVelocity(const RobotStateSample& s, int num_base_dofs,
                   const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> v);

}  // namespace tether
