#pragma once
// Cost terms: stage costs l(x, u, t) (a rate, integrated by the solver as l dt) and terminal costs
// phi(x, t), each with its value and a quadratic approximation added into a QuadraticModel. Each
// term creates its data (term_data.hpp) and is evaluated with it.

#include <memory>

#include "robot_server/ocp/quadratic_model.hpp"
#include "robot_server/ocp/term_data.hpp"
#include "robot_server/ocp/types.hpp"

namespace tether {

class StageCost {
 public:
  virtual ~StageCost() = default;
  /// The term's data; shared: the worker's shared data (null: the term makes what it needs).
  virtual std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const;
  virtual double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const = 0;
  /// Adds scale * (value, gradient, Hessian or its Gauss-Newton approximation) into model.
  virtual void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                         TermData& data, QuadraticModel& model) const = 0;
};

class TerminalCost {
 public:
  virtual ~TerminalCost() = default;
  /// The term's data; shared: the worker's shared data (null: the term makes what it needs).
  virtual std::unique_ptr<TermData> createData(SharedData* shared = nullptr) const;
  virtual double value(double t, ConstVectorRef x, TermData& data) const = 0;
  /// Adds scale * (value, dx, dxx) into model (du, duu, dux untouched).
  virtual void addQuadraticApproximation(double t, ConstVectorRef x, double scale, TermData& data,
                                         QuadraticModel& model) const = 0;
};

/// l = 1/2 (x - x_ref)' Q (x - x_ref) + 1/2 (u - u_ref)' R (u - u_ref).
class QuadraticStageCost final : public StageCost {
 public:
  QuadraticStageCost(Matrix Q, Matrix R, Vector x_ref, Vector u_ref);
  double value(double t, ConstVectorRef x, ConstVectorRef u, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, ConstVectorRef u, double scale,
                                 TermData& data, QuadraticModel& model) const override;

 private:
  Matrix Q_, R_;
  Vector x_ref_, u_ref_;
};

/// phi = 1/2 (x - x_ref)' Q (x - x_ref).
class QuadraticTerminalCost final : public TerminalCost {
 public:
  QuadraticTerminalCost(Matrix Q, Vector x_ref);
  double value(double t, ConstVectorRef x, TermData& data) const override;
  void addQuadraticApproximation(double t, ConstVectorRef x, double scale, TermData& data,
                                 QuadraticModel& model) const override;

 private:
  Matrix Q_;
  Vector x_ref_;
};

}  // namespace tether
