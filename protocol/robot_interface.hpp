#pragma once
// The robot as the robot server sees it: the newest RobotStateSample in, JointCommandSamples out,
// whether the in-process simulator, the simulator over DDS or a hardware driver sits behind it.
// The wire types (tether_RobotState, tether_JointCommand) appear only in the implementations that
// carry them (protocol/state_codec.hpp).
//
// Joint order: every joint vector (the state's q, dq, tau; the command's tau_ff, q_ref, dq_ref, kp,
// kd) lists the URDF's actuated joints in the order RobotModel::joint_names gives them
// (common/model/robot_model.hpp: depth first, siblings in file order).

#include <string>

#include <Eigen/Core>

#include "protocol/robot_samples.hpp"

namespace tether {

/// The robot as the robot server sees it, whatever sits behind it. latestState() and
/// sendCommand() are called from the server's control thread (one thread for each, which may be
/// the same); neither blocks on the robot.
class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  /// Copies the newest valid state into out; false when none arrived yet. Allocates nothing.
  virtual bool latestState(RobotStateSample& out) = 0;
  /// Sends a command in the joint order of the state. The implementation sets seq and stamp_ns
  /// when it sends (the caller's values are ignored). Allocates nothing.
  virtual void sendCommand(const JointCommandSample& command) = 0;
  /// One line for logs, e.g. "in-process simulator (lockstep)" or "DDS
  /// tether/<robot>/{state,command}".
  virtual std::string describe() const = 0;
};

/// tau = tau_ff + kp (q_ref - q) + kd (dq_ref - dq) of a command at (q, dq), n = q.size() entries
/// (dq and tau of the same size, at most the command's joints). Allocates nothing.
void commandTorque(const JointCommandSample& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& dq, Eigen::Ref<Eigen::VectorXd> tau);

}  // namespace tether
