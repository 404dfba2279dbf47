#pragma once
// The state estimate: the robot's measured state -> the WBC's measured state (q, v; the model's
// coordinates by protocol/state_codec.hpp, the yaw unwrapped here), the MPC's state x, the
// end-effector, the feet and the contact wrench at the F/T sensor.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/clock.hpp"
#include "common/model/robot_data.hpp"
#include "common/model/robot_model.hpp"
#include "common/model/robot_setup.hpp"
#include "common/model/tool_load.hpp"
#include "protocol/robot_interface.hpp"
#include "robot_server/server/target_governor.hpp"

namespace tether {

/// The robot as measured this tick (model coordinates; F_w).
struct MeasuredState {
  Eigen::VectorXd q, v;  // floating base as position + ZYX Euler angles (yaw unwrapped), v = dq/dt
  Eigen::VectorXd x;     // the MPC's state: (h_com, q) for a floating base, q for a fixed one
  Eigen::Vector3d ee_position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ee_rotation = Eigen::Matrix3d::Identity();
  YawFrame base;          // the base position and yaw (zero for a fixed base)
  Eigen::Matrix3Xd feet;  // per foot, its position
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();   // at the F/T sensor, tool removed
  Eigen::Vector3d contact_torque = Eigen::Vector3d::Zero();  // about the sensor origin
  // The same wrench's torque about the tool point (the end effector): tau - r x f, r from the
  // sensor to the end effector. What the wrench feedback carries.
  Eigen::Vector3d contact_torque_tool = Eigen::Vector3d::Zero();
};

enum class StateStatus : std::uint8_t {
  kFresh,   // a state, new or within the timeout
  kSilent,  // none yet, or the same one beyond the timeout
  kFault,   // the robot's state cannot be used (fault() says why)
};

class StateEstimator {
 public:
  /// foot_frames: empty for a fixed base; ft_frame: the F/T sensor's frame, whose tool load is
  /// removed from the measured wrench (-1: no sensor, the contact wrench is zero); timeout: a state
  /// unchanged for longer is silent.
  StateEstimator(const RobotModel& model, int ee_frame, std::vector<int> foot_frames, int ft_frame,
                 ToolLoad tool, TimeNs timeout);
  /// The robot of a setup (which outlives the estimator): its end effector, feet, F/T sensor and
  /// tool load.
  StateEstimator(const RobotSetup& robot, TimeNs timeout);

  /// Reads the robot's newest state and decodes it.
  StateStatus update(RobotInterface& robot, TimeNs now);
  const MeasuredState& state() const { return state_; }
  /// A state has been decoded (the poses of state() mean something).
  bool haveState() const { return have_state_; }
  const std::string& fault() const { return fault_; }
  const ToolLoad& tool() const { return tool_; }
  /// Removes the tool's inertial force too (walking: the gait's, felt at the sensor): m a_c and
  /// its moment, a_c the tool's centre of mass acceleration from the measured velocities between
  /// states, low-pass filtered at cutoff_hz. Off by default (the weight alone).
  void compensateToolInertia(bool on, double cutoff_hz = 20.0);

 private:
  StateStatus decode();
  void updateKinematics();
  void removeToolInertia();

  const RobotModel& model_;
  bool floating_;
  int nj_;
  int ee_frame_;
  std::vector<int> foot_frames_;
  int ft_frame_;
  ToolLoad tool_;
  TimeNs timeout_;
  RobotData data_;

  RobotStateSample sample_;
  std::uint64_t last_seq_ = 0;
  TimeNs last_time_ = 0;
  bool have_state_ = false;
  double last_yaw_ = 0.0;
  // The tool's inertial compensation.
  bool tool_inertia_ = false;
  double tool_cutoff_hz_ = 20.0;
  bool new_sample_ = false;
  TimeNs sample_time_ = 0, previous_sample_time_ = 0;
  bool have_tool_velocity_ = false;
  Eigen::Vector3d tool_velocity_ = Eigen::Vector3d::Zero();      // centre of mass, F_w
  Eigen::Vector3d tool_acceleration_ = Eigen::Vector3d::Zero();  // filtered
  MeasuredState state_;
  std::string fault_;
};

}  // namespace tether
