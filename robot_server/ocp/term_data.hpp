#pragma once
// The data side of the Model/Data split. Systems, costs and constraints are immutable models; what
// an evaluation writes lives in data objects the model creates: SharedData for what the terms of
// one node share (a robot's kinematics at the node's x), TermData for one term's own scratch.
// A solver worker owns one SharedData and one data object per term (ProblemData), so no two
// threads ever write the same data.

namespace tether {

/// What the dynamics and the terms of one node share: one per solver worker, made by the problem's
/// shared-data factory and handed to every createData() of that worker's ProblemData.
struct SharedData {
  virtual ~SharedData() = default;
};

/// One cost or constraint term's data: made by its createData() (sized there) and passed back to
/// each of its evaluations. A term that needs none uses the base (empty) type.
struct TermData {
  virtual ~TermData() = default;
};

}  // namespace tether
