#include "common/model/dynamics.hpp"

namespace tether {

template const RobotData::MatrixX& crba<double>(const RobotModel&, RobotData&, ConfigRef<double>);
template const RobotData::VectorX& rnea<double>(const RobotModel&, RobotData&, ConfigRef<double>,
                                                ConfigRef<double>, ConfigRef<double>,
                                                std::span<const FrameWrench>);
template const RobotData::VectorX& nonLinearEffects<double>(const RobotModel&, RobotData&,
                                                            ConfigRef<double>, ConfigRef<double>);
template const RobotData::VectorX& computeGeneralizedGravity<double>(const RobotModel&, RobotData&,
                                                                     ConfigRef<double>);
template const RobotData::Matrix6X& ccrba<double>(const RobotModel&, RobotData&, ConfigRef<double>,
                                                  ConfigRef<double>);
template const RobotData::Matrix3X& jacobianCenterOfMass<double>(const RobotModel&, RobotData&,
                                                                 ConfigRef<double>);

}  // namespace tether
