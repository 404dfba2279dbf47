#include "robot_server/ocp/constraint.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace tether {

std::unique_ptr<TermData> StateInputConstraint::createData(SharedData*) const {
  return std::make_unique<TermData>();
}

LinearStateInputConstraint::LinearStateInputConstraint(Matrix C, Matrix D, Vector e)
    : C_(std::move(C)), D_(std::move(D)), e_(std::move(e)) {
  if (C_.rows() != e_.size() || D_.rows() != e_.size()) {
    throw std::invalid_argument("ocp: LinearStateInputConstraint: C (" + std::to_string(C_.rows()) +
                                " rows) and D (" + std::to_string(D_.rows()) +
                                " rows) must have as many rows as e (" + std::to_string(e_.size()) +
                                ")");
  }
}

void LinearStateInputConstraint::value(double, ConstVectorRef x, ConstVectorRef u, TermData&,
                                       VectorRef g) const {
  g = e_;
  g.noalias() += C_ * x;
  g.noalias() += D_ * u;
}

void LinearStateInputConstraint::linearApproximation(double t, ConstVectorRef x, ConstVectorRef u,
                                                     TermData& data, VectorRef g, MatrixRef dg_dx,
                                                     MatrixRef dg_du) const {
  value(t, x, u, data, g);
  dg_dx = C_;
  dg_du = D_;
}

}  // namespace tether
