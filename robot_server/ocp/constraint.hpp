#pragma once
// Constraint terms g(x, u, t) of fixed dimension: as equalities g = 0 (projection or augmented
// Lagrangian) or as inequalities g >= 0 (relaxed log barrier); the problem decides which. Each term
// creates its data (term_data.hpp) and is evaluated with it.

#include <memory>

#include "robot_server/ocp/term_data.hpp"
#include "robot_server/ocp/types.hpp"

namespace tether {

class StateInputConstraint {
 public:
  virtual ~StateInputConstraint() = default;
  virtual int dim() const = 0;
  /// The term's data; shared: the worker's shared data (null: the term makes what it needs).
  virtual std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const;
  virtual void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                     VectorRef g) const = 0;
  /// g and its Jacobians dg_dx (dim x nx), dg_du (dim x nu).
  virtual void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                                   VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const = 0;
};

/// g = C x + D u + e.
class LinearStateInputConstraint final : public StateInputConstraint {
 public:
  LinearStateInputConstraint(Matrix C, Matrix D, Vector e);
  int dim() const override { return static_cast<int>(e_.size()); }
  void value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
             VectorRef g) const override;
  void linearApproximation(double t, ConstVectorRef x, ConstVectorRef u, TermData& data,
                           VectorRef g, MatrixRef dg_dx, MatrixRef dg_du) const override;

 private:
  Matrix C_, D_;
  Vector e_;
};

}  // namespace tether
