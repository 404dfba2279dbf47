#include "robot_server/teleop/controller_mode.hpp"

#include <stdexcept>

namespace tether {

const char* controllerModeName(ControllerMode mode) {
  switch (mode) {
    case ControllerMode::kBaseline:
      return "baseline";
    case ControllerMode::kFeedforward:
      return "feedforward";
    case ControllerMode::kAugmented:
      return "augmented";
    case ControllerMode::kFullFeedback:
      return "full_feedback";
    case ControllerMode::kOracle:
      return "oracle";
  }
  return "unknown";
}

ControllerMode parseControllerMode(const std::string& name) {
  for (ControllerMode mode :
       {ControllerMode::kBaseline, ControllerMode::kFeedforward, ControllerMode::kAugmented,
        ControllerMode::kFullFeedback, ControllerMode::kOracle}) {
    if (name == controllerModeName(mode)) return mode;
  }
  throw std::invalid_argument(
      "must be one of baseline, feedforward, augmented, full_feedback, "
      "oracle (got '" +
      name + "')");
}

TargetPrediction targetPredictionFor(ControllerMode mode) {
  return mode == ControllerMode::kBaseline ? TargetPrediction::kHold
                                           : TargetPrediction::kConstantVelocity;
}

}  // namespace tether
