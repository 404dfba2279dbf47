#pragma once
// Delay-aware shaping of the target along the contact force (the transparency layer beside the
// two-port passivity layer). Across a delayed link the position-force loop (hand -> target ->
// robot -> contact force -> hand) closes through a round trip: a stiff contact then answers the
// hand one round trip late, the late push throws the hand back, and the tool bounces. While the
// robot pushes back (|F| above a threshold), the target's component along the force follows the
// hand through a first-order lag whose bandwidth is phase_rad / (2 pi round trip): the loop's gain
// falls above that bandwidth, where the round trip's phase would make it grow. Motion across the
// force (a slide) and the force itself pass untouched, so a steady push is felt in full; with no
// delay to speak of (round trip <= min_round_trip_s) nothing is shaped.

#include <Eigen/Core>

namespace tether {

struct ContactShapingParameters {
  bool enabled = true;
  double phase_rad = 0.15;          // the round trip's phase at the lag's corner
  double min_round_trip_s = 0.006;  // at or below: no shaping (the loop's own ticks)
  double contact_force_n = 2.0;     // |F| (robot newtons) above which the robot pushes back
  double release_hz = 10.0;         // out of contact the lag returns to the hand this fast
};

class ContactShaping {
 public:
  explicit ContactShaping(ContactShapingParameters parameters);

  /// One tick of length dt: the hand's target (x_d, v_d), the contact force fed back (robot
  /// newtons) and the loop's round trip (s, <= 0: not known). Positions, velocities and force
  /// in one frame. Returns the target to send in x, v.
  void update(const Eigen::Vector3d& x_d, const Eigen::Vector3d& v_d, const Eigen::Vector3d& force,
              double round_trip_s, double dt, Eigen::Vector3d& x, Eigen::Vector3d& v);

 private:
  ContactShapingParameters parameters_;
  Eigen::Vector3d lag_ = Eigen::Vector3d::Zero();  // sent - hand's
};

}  // namespace tether
