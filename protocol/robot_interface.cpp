#include "protocol/robot_interface.hpp"

namespace tether {

void commandTorque(const JointCommandSample& c, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& dq, Eigen::Ref<Eigen::VectorXd> tau) {
  eigen_assert(dq.size() == q.size() && tau.size() == q.size() && q.size() <= c.numJoints());
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    tau(j) = c.tau_ff(j) + c.kp(j) * (c.q_ref(j) - q(j)) + c.kd(j) * (c.dq_ref(j) - dq(j));
  }
}

}  // namespace tether
