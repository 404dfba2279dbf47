#pragma once
// Vector and matrix types of the optimal control layer: dynamic-size double precision Eigen, passed
// by Ref so columns of trajectory matrices and blocks of workspace matrices go in without copies.

#include <Eigen/Core>

namespace tether {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using ConstVectorRef = const Eigen::Ref<const Eigen::VectorXd>&;
using ConstMatrixRef = const Eigen::Ref<const Eigen::MatrixXd>&;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXd>;

}  // namespace tether
