#pragma once
// The safe stop's posture trajectory: on an e-stop the WBC holds the posture the robot had (stance,
// base pose, arm); a legged robot that stays stopped lowers its base to rest on its feet (legs
// folded within their limits, feet in place, arm held relative to the base) on a minimum-jerk
// profile of bounded vertical speed, and on release stands back up the same way.
//
//   SafeStop stop(model, feet, settings);
//   stop.engage(q_measured, t);            // e-stop engaged
//   stop.update(t); reference.q = stop.q(); reference.v = stop.v();
//   stop.release(t);                       // e-stop released: kStandingUp, then kOff

#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"

namespace tether {

enum class StopPhase : std::uint8_t { kOff, kHolding, kLowering, kResting, kStandingUp };
/// "holding stance" (or "holding posture" for a fixed base), "lowering to rest", ...
const char* stopPhaseName(StopPhase phase, bool legged);

struct SafeStopSettings {
  double lower_after_s = 5.0;          // stopped this long: the base starts going down
  double rest_height_fraction = 0.65;  // of the base's height above the feet at the stop
  double rest_speed = 0.04;            // m/s: peak vertical speed of the base
};

class SafeStop {
 public:
  /// foot_frames: the frames a floating base stands on (empty for a fixed base: no lowering).
  SafeStop(const RobotModel& model, std::vector<int> foot_frames, SafeStopSettings settings);

  /// Engaged at t with the measured configuration q: holds it (while standing up after a release,
  /// holds where the reference is). Solves the rest pose. Allocates nothing.
  void engage(const Eigen::VectorXd& q, double t);
  /// Released at t: off at once while the base is at its standing height, else stands up first.
  void release(double t);
  /// Forgets the stop (after damping or a loss of the robot's state: the posture is no longer the
  /// robot's); the next engage() starts from the measured one.
  void reset() { phase_ = StopPhase::kOff; }
  /// Advances to t: the phase, and the reference q(), v() (model coordinates, v = dq/dt).
  StopPhase update(double t);

  StopPhase phase() const { return phase_; }
  bool active() const { return phase_ != StopPhase::kOff; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& v() const { return v_; }
  /// How far the base goes down at rest (m; 0: it does not, a fixed base or no feasible rest).
  double restDrop() const { return drop_; }

 private:
  /// A move of the interpolation s (0: standing, 1: at rest) from s_from to s_to starting at t.
  void beginSegment(double s_from, double s_to, double t);
  /// q_rest_ from q_stand_ with the base drop m lower, feet in place; false when the legs cannot.
  bool solveRestPose(double drop);

  const RobotModel& model_;
  std::vector<int> feet_;
  SafeStopSettings settings_;
  int nb_, nj_;
  RobotData data_;
  StopPhase phase_ = StopPhase::kOff;
  bool released_ = false;
  double engaged_at_ = 0.0;
  double drop_ = 0.0;
  double full_duration_ = 0.0;  // s for s from 0 to 1 at the speed bound
  // Interpolation s: the current segment.
  double s_ = 0.0, s_from_ = 0.0, s_to_ = 0.0, segment_start_ = 0.0, segment_duration_ = 0.0;
  Eigen::VectorXd q_stand_, q_rest_, q_, v_;
  // Rest-pose solve (preallocated).
  Eigen::MatrixXd J_, JJt_;
  Eigen::VectorXd error_, y_, dq_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  Eigen::Matrix3Xd feet_world_;
};

}  // namespace tether
