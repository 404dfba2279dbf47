#include "common/model/kinematics.hpp"

namespace tether {

template void forwardKinematics<double>(const RobotModel&, RobotData&, ConfigRef<double>);
template void updateFramePlacements<double>(const RobotModel&, RobotData&);
template const RobotData::Matrix6X& frameJacobian<double>(const RobotModel&, RobotData&, int);
template void computeFrameJacobians<double>(const RobotModel&, RobotData&, ConfigRef<double>);
template const Eigen::Vector3d& centerOfMass<double>(const RobotModel&, RobotData&,
                                                     ConfigRef<double>);

}  // namespace tether
