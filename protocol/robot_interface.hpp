#pragma once
// The robot as the robot server sees it: the newest RobotState in, JointCommands out, whether the
// in-process simulator, the simulator over DDS or a hardware driver sits behind it.
//
// Joint order: every joint array (RobotState q, dq, tau; JointCommand tau_ff, q_ref, dq_ref, kp,
// kd) lists the URDF's actuated joints in the order RobotModel::joint_names gives them
// (common/model/robot_model.hpp: depth first, siblings in file order); entries [0, num_joints).

#include <string>

#include <Eigen/Core>

#include "protocol/idl/tether.h"

namespace tether {

/// The robot as the robot server sees it, whatever sits behind it. latestState() and
/// sendCommand() are called from the server's control thread (one thread for each, which may be
/// the same); neither blocks on the robot.
class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  /// Copies the newest valid state into out; false when none arrived yet. Allocates nothing.
  virtual bool latestState(tether_RobotState& out) = 0;
  /// Sends a command in the joint order of the state. The implementation sets seq and stamp_ns
  /// when it sends (the caller's values are ignored). Allocates nothing.
  virtual void sendCommand(const tether_JointCommand& command) = 0;
  /// One line for logs, e.g. "in-process simulator (lockstep)" or "DDS
  /// tether/<robot>/{state,command}".
  virtual std::string describe() const = 0;
};

/// tau = tau_ff + kp (q_ref - q) + kd (dq_ref - dq) of a command at (q, dq), n = q.size() entries
/// (dq and tau of the same size, at most tether_MAX_JOINTS). Allocates nothing.
void commandTorque(const tether_JointCommand& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& dq, Eigen::Ref<Eigen::VectorXd> tau);

}  // namespace tether
