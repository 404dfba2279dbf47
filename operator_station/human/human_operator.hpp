#pragma once
// The simulated person at the device: a hand of some mass that grasps the handle and pulls it
// toward an intended trajectory through its stiffness and damping, so that the forces the device
// renders push back on the hand as they would on a person. For approach-and-push the hand moves
// along a direction until it feels contact, then regulates a target force as a person would.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "operator_station/human/intended_trajectory.hpp"

namespace tether {

struct HandParameters {
  double mass_kg = 0.4;              // hand and forearm share moving with the handle
  double stiffness_n_per_m = 250.0;  // grip/arm stiffness toward the intended position
  double damping_ns_per_m = 12.0;
  // The grip: stiffness and damping both scale with a grip factor that wanders smoothly (seeded)
  // between grip_min and grip_max over about grip_period_s (a person firms and relaxes the hand;
  // arm stiffness and damping rise together with co-contraction). 1, 1: a constant grip.
  double grip_min = 1.0;
  double grip_max = 1.0;
  double grip_period_s = 1.5;
  std::uint64_t grip_seed = 1;
};

/// A person's arm holding a desk-top device's handle, from measurements of the human arm: the
/// endpoint mass, damping and stiffness of a relaxed hold (0.55 kg, 6.5 N s/m, 135 N/m: a
/// mass-damper-spring fit of the arm holding a haptic manipulandum, van Beek et al., Scientific
/// Reports 5:18004, 2015), rising together with grip and co-contraction up to three times
/// (Hasser and Cutkosky 2002: damping and stiffness grow steadily with grip force; Gomi and Osu
/// 1998: arm stiffness and viscosity roughly proportional to the joint torque held).
HandParameters humanArmHand(std::uint64_t grip_seed);

struct PushParameters {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // F_h, unit
  double approach_speed_m_s = 0.03;
  double max_travel_m = 0.07;
  double contact_threshold_n = 1.0;  // felt force against the direction that means "contact"
  double target_force_n = 5.0;       // force the hand then applies along the direction
  double ramp_s = 0.3;
};

/// A twist of the wrist: from start_s for duration_s the hand means to turn the handle steadily
/// about axis (F_h) at rate_rad_s, then holds; it pulls the handle toward that rotation through a
/// wrist stiffness and damping.
struct TwistParameters {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit
  double rate_rad_s = 0.3;
  double start_s = 0.0;
  double duration_s = 2.0;
  double stiffness_nm_per_rad = 2.0;  // a relaxed wrist holding a stylus
  double damping_nms_per_rad = 0.05;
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
  /// The wrist: from now on the hand also twists the handle (torque()).
  void setTwist(const TwistParameters& twist) { twist_ = twist; }
  /// The hand's torque on the handle (F_h) at time t, the handle at orientation q turning at w;
  /// zero without a twist.
  Eigen::Vector3d torque(double t, const Eigen::Quaterniond& q, const Eigen::Vector3d& w) const;
  /// The intended position the hand pulls toward (for recording and tests).
  Eigen::Vector3d intendedPosition(double t) const;
  /// The whole intended sample at t: position, velocity, acceleration and, for a motion with an
  /// orientation, the wrist's (approach-and-push: the approach, no orientation).
  IntendedSample intended(double t) const;
  double handMass() const { return hand_.mass_kg; }
  /// The grip factor at time t (stiffness and damping are the hand's times this).
  double gripFactor(double t) const;
  const HandParameters& hand() const { return hand_; }
  /// For push: whether contact has been felt and when.
  bool inContact() const { return contact_time_.has_value(); }
  double duration() const;

 private:
  HandParameters hand_;
  std::unique_ptr<IntendedTrajectory> trajectory_;
  std::optional<PushParameters> push_;
  std::optional<TwistParameters> twist_;
  std::array<double, 3> grip_phase_{};  // of the grip's three slow components
  std::optional<double> contact_time_;
  Eigen::Vector3d contact_position_ = Eigen::Vector3d::Zero();
};

}  // namespace tether
