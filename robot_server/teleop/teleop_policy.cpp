#include "robot_server/teleop/teleop_policy.hpp"

namespace tether {

Eigen::MatrixXd targetReference(ControllerMode mode, ConstVectorRef x_d, ConstVectorRef v_d,
                                ConstVectorRef times, double t0) {
  Eigen::MatrixXd y_d(x_d.size(), times.size());
  for (Eigen::Index i = 0; i < times.size(); ++i) {
    y_d.col(i) = x_d;
    if (mode != ControllerMode::kBaseline) y_d.col(i) += (times(i) - t0) * v_d;
  }
  return y_d;
}

}  // namespace tether
