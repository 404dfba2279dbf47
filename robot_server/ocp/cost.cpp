#include "robot_server/ocp/cost.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace tether {
namespace {

void requireSquare(const Matrix& M, Eigen::Index n, const char* what) {
  if (M.rows() != n || M.cols() != n) {
    throw std::invalid_argument(std::string("ocp: ") + what + " must be " + std::to_string(n) +
                                "x" + std::to_string(n) + " (got " + std::to_string(M.rows()) +
                                "x" + std::to_string(M.cols()) + ")");
  }
}

/// 1/2 e' M e with e = v - ref, without temporaries.
double halfQuadraticForm(const Matrix& M, ConstVectorRef v, const Vector& ref) {
  double sum = 0.0;
  for (Eigen::Index j = 0; j < M.cols(); ++j) sum += (v(j) - ref(j)) * M.col(j).dot(v - ref);
  return 0.5 * sum;
}

/// gradient += scale M (v - ref), without temporaries.
void addScaledProduct(const Matrix& M, ConstVectorRef v, const Vector& ref, double scale,
                      Vector& gradient) {
  for (Eigen::Index j = 0; j < M.cols(); ++j) gradient += (scale * (v(j) - ref(j))) * M.col(j);
}

}  // namespace

std::unique_ptr<TermData> StageCost::createData(SharedData*) const {
  return std::make_unique<TermData>();
}

std::unique_ptr<TermData> TerminalCost::createData(SharedData*) const {
  return std::make_unique<TermData>();
}

QuadraticStageCost::QuadraticStageCost(Matrix Q, Matrix R, Vector x_ref, Vector u_ref)
    : Q_(std::move(Q)), R_(std::move(R)), x_ref_(std::move(x_ref)), u_ref_(std::move(u_ref)) {
  requireSquare(Q_, x_ref_.size(), "QuadraticStageCost: Q");
  requireSquare(R_, u_ref_.size(), "QuadraticStageCost: R");
}

double QuadraticStageCost::value(double, ConstVectorRef x, ConstVectorRef u, TermData&) const {
  return halfQuadraticForm(Q_, x, x_ref_) + halfQuadraticForm(R_, u, u_ref_);
}

void QuadraticStageCost::addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u,
                                                   double scale, TermData& data,
                                                   QuadraticModel& model) const {
  model.value += scale * value(t, x, u, data);
  addScaledProduct(Q_, x, x_ref_, scale, model.dx);
  addScaledProduct(R_, u, u_ref_, scale, model.du);
  model.dxx += scale * Q_;
  model.duu += scale * R_;
}

QuadraticTerminalCost::QuadraticTerminalCost(Matrix Q, Vector x_ref)
    : Q_(std::move(Q)), x_ref_(std::move(x_ref)) {
  requireSquare(Q_, x_ref_.size(), "QuadraticTerminalCost: Q");
}

double QuadraticTerminalCost::value(double, ConstVectorRef x, TermData&) const {
  return halfQuadraticForm(Q_, x, x_ref_);
}

void QuadraticTerminalCost::addQuadraticApproximation(double t, ConstVectorRef x, double scale,
                                                      TermData& data, QuadraticModel& model) const {
  model.value += scale * value(t, x, data);
  addScaledProduct(Q_, x, x_ref_, scale, model.dx);
  model.dxx += scale * Q_;
}

}  // namespace tether
