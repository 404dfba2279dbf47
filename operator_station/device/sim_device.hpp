#pragma once
// The simulated haptic device: the paper's device model M dv_h/dt + C v_h = f_hf + f_hu + B v_h
// (gravity pre-compensated, B a stabilizing damping -b I), with a constant isotropic mass so that
// C = 0, driven by the human-operator model. It advances to the clock's time on every read(), in
// fixed steps, integrating each step exactly for the forces held over it. Its wrist is a passive
// gimbal that the hand turns as it means to (the intended orientation, exactly).

#include <memory>

#include "common/clock.hpp"
#include "operator_station/device/haptic_device.hpp"
#include "operator_station/human/human_operator.hpp"

namespace tether {

struct SimDeviceParameters {
  DeviceSpecs specs{.max_force_n = 12.0,
                    .workspace_radius_m = 0.075,
                    .max_stiffness_n_per_m = 3000.0,
                    .max_damping_ns_per_m = 20.0,
                    .button_count = 1,
                    .renders_force = true};
  double mass_kg = 0.25;                 // handle and linkage, reflected to the handle
  double damping_ns_per_m = 2.0;         // b > 0: the damping that stabilizes the device
  double wall_stiffness_n_per_m = 2000;  // mechanical end stops at the workspace sphere
  double wall_damping_ns_per_m = 10;
  double max_speed_m_s = 1.0;  // over-speed: forces off above this speed
  double watchdog_s = 0.05;    // forces off when not commanded for this long
  double step_s = 0.001;       // integration step
  int clutch_button = 0;       // which button the human's clutch presses
  /// The handle's rotation (a wrist), one of two kinds:
  /// - rotation_inertia_kg_m2 > 0: a rigid handle of that inertia about its centre, with the
  ///   damping that stabilizes it, turned by the hand's torque and the rendered torque (rendered
  ///   when the specs say renders_torque);
  /// - otherwise, with wrist, the handle turns exactly as the operator's motion intends (a motion
  ///   without an orientation leaves the device position-only).
  double rotation_inertia_kg_m2 = 0.0;
  double rotation_damping_nms_per_rad = 0.01;
  bool wrist = true;
};

class SimDevice final : public HapticDevice {
 public:
  /// human may be null (nobody holds the handle).
  SimDevice(Clock& clock, SimDeviceParameters parameters,
            std::shared_ptr<HumanOperatorModel> human);

  void open() override;
  void close() override;
  DeviceReading read() override;
  void commandForce(const Eigen::Vector3d& force_n) override;
  void commandWrench(const Eigen::Vector3d& force_n, const Eigen::Vector3d& torque_nm) override;
  void enableForces(bool enable) override;
  DeviceSpecs specs() const override { return parameters_.specs; }
  DeviceStatus status() const override;
  std::string name() const override { return "sim"; }

  /// The force the device rendered on the handle in the last step (F_h).
  const Eigen::Vector3d& renderedForce() const { return rendered_force_; }
  const Eigen::Vector3d& humanForce() const { return human_force_; }
  /// The torque the device rendered on the handle in the last step (F_h).
  const Eigen::Vector3d& renderedTorque() const { return rendered_torque_; }
  /// Starts the handle at position with zero velocity (before open()).
  void setInitialPosition(const Eigen::Vector3d& position) { position_ = position; }

 private:
  void step(double t);
  ForceOffCause offCause(double t) const;

  Clock& clock_;
  SimDeviceParameters parameters_;
  std::shared_ptr<HumanOperatorModel> human_;
  bool open_ = false;
  bool software_enabled_ = true;
  bool over_speed_ = false;
  TimeNs t0_ = 0;
  double sim_time_ = 0.0;  // seconds since open()
  double last_command_time_ = -1;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d commanded_force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rendered_force_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d human_force_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d commanded_torque_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rendered_torque_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_ = Eigen::Vector3d::Zero();  // at the end of the last step
};

/// One exact step of m dv/dt = F - b v with F held constant: returns (x, v) after dt.
void integrateMassDamper(double mass, double damping, const Eigen::Vector3d& force, double dt,
                         Eigen::Vector3d& x, Eigen::Vector3d& v);

}  // namespace tether
