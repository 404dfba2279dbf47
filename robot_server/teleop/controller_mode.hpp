#pragma once
// The controller modes of DESIGN.md behind one switch: what target the MPC is given and what
// feedback the whole-body controller applies.

#include <string>

#include "robot_server/ocp/target_augmentation.hpp"

namespace tether {

enum class ControllerMode {
  kBaseline,      // y_d = (x_d, ..., x_d) held; no feedback
  kFeedforward,   // x_d,i = x_d + (i/n) v_d T; no feedback
  kAugmented,     // (x_d, v_d) as augmented states; K_aug on the newest target (the paper)
  kFullFeedback,  // as augmented; K on the full state
  kOracle,        // benchmark only: re-solved to convergence at every tick with the true target
};

const char* controllerModeName(ControllerMode mode);
/// Parses "baseline", "feedforward", "augmented", "full_feedback", "oracle"; throws
/// std::invalid_argument listing them otherwise.
ControllerMode parseControllerMode(const std::string& name);

/// How the MPC predicts the target over its horizon in this mode: held for the baseline, constant
/// velocity otherwise (for feedforward this is exactly the paper's integrated reference).
TargetPrediction targetPredictionFor(ControllerMode mode);

}  // namespace tether
