#include "robot_server/wbc/joint_command.hpp"

#include <cmath>

namespace tether {

void torqueCommand(const WbcOutput& out, const WbcReference& reference, const Eigen::VectorXd& kp,
                   const Eigen::VectorXd& kd, int num_base_dofs, JointCommandSample& command) {
  const int nj = static_cast<int>(out.tau.size());
  for (int j = 0; j < nj; ++j) {
    command.tau_ff(j) = out.tau(j);
    command.q_ref(j) = reference.q(num_base_dofs + j);
    command.dq_ref(j) = reference.v(num_base_dofs + j);
    command.kp(j) = kp(j);
    command.kd(j) = kd(j);
  }
}

void dampingCommand(const Eigen::VectorXd& q, bool q_known, const Eigen::VectorXd& kd,
                    int num_base_dofs, JointCommandSample& command) {
  const int nj = static_cast<int>(kd.size());
  for (int j = 0; j < nj; ++j) {
    const double q_j = q(num_base_dofs + j);
    command.tau_ff(j) = 0.0;
    command.q_ref(j) = q_known && std::isfinite(q_j) ? q_j : 0.0;
    command.dq_ref(j) = 0.0;
    command.kp(j) = 0.0;
    command.kd(j) = kd(j);
  }
}

}  // namespace tether
