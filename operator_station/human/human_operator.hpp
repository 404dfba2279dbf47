#pragma once
// The simulated person at the device: a hand of some mass that grasps the handle and pulls it
// toward an intended trajectory through its stiffness and damping, so that the forces the device
// renders push back on the hand as they would on a person. For approach-and-push the hand moves
// along a direction until it feels contact, then regulates a target force as a person would.

#include <memory>
#include <optional>

#include <Eigen/Core>

#include "operator_station/human/intended_trajectory.hpp"

namespace tether {

struct HandParameters {
  double mass_kg = 0.4;              // hand and forearm share moving with the handle
  double stiffness_n_per_m = 250.0;  // grip/arm stiffness toward the intended position
  double damping_ns_per_m = 12.0;
};

struct PushParameters {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // F_h, unit
  double approach_speed_m_s = 0.03;
  double max_travel_m = 0.07;
  double contact_threshold_n = 1.0;  // felt force against the direction that means "contact"
  double target_force_n = 5.0;       // force the hand then applies along the direction
  double ramp_s = 0.3;
};

class HumanOperatorModel {
 public:
  HumanOperatorModel(HandParameters hand, std::unique_ptr<IntendedTrajectory> trajectory);
  HumanOperatorModel(HandParameters hand, PushParameters push);

  /// The hand's force on the handle (F_h) at time t, device state (x, v), and the force the device
  /// renders on the hand (felt_force, F_h) during the last step.
  Eigen::Vector3d force(double t, const Eigen::Vector3d& x, const Eigen::Vector3d& v,
                        const Eigen::Vector3d& felt_force);
  bool clutchHeld(double t) const;
  /// The intended position the hand pulls toward (for recording and tests).
  Eigen::Vector3d intendedPosition(double t) const;
  double handMass() const { return hand_.mass_kg; }
  const HandParameters& hand() const { return hand_; }
  /// For push: whether contact has been felt and when.
  bool inContact() const { return contact_time_.has_value(); }
  double duration() const;

 private:
  HandParameters hand_;
  std::unique_ptr<IntendedTrajectory> trajectory_;
  std::optional<PushParameters> push_;
  std::optional<double> contact_time_;
  Eigen::Vector3d contact_position_ = Eigen::Vector3d::Zero();
};

}  // namespace tether
