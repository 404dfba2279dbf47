// The robot side of the torque feedback: the wrench's torque moved from the F/T sensor to the
// tool point by the state estimate (a force through the tool point has no torque about it), and
// the target governor's rotational passivity axes, which turn the MPC's orientation target against
// the measured torque only as far as the budget allows and pass it untouched without torque.

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "common/deploy_files.hpp"
#include "common/model/kinematics.hpp"
#include "common/model/robot_setup.hpp"
#include "common/rotations.hpp"
#include "robot_server/server/state_estimate.hpp"
#include "robot_server/server/target_governor.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

/// A robot interface reporting one state.
class FixedState final : public RobotInterface {
 public:
  explicit FixedState(RobotStateSample s) : s_(std::move(s)) {}
  bool latestState(RobotStateSample& out) override {
    out = s_;
    return true;
  }
  void sendCommand(const JointCommandSample&) override {}
  std::string describe() const override { return "fixed"; }

 private:
  RobotStateSample s_;
};

TEST(ToolPointTorque, AForceThroughTheToolPointHasNoTorqueAboutItAnOffsetOneHasDxF) {
  const RobotSetup robot = loadRobotSetup(shippedRobotUrdf("arm_fixed_base"), "");
  const RobotModel& model = robot.model();
  // Where the sensor and the tool point are at the nominal pose, from the model's kinematics.
  RobotData data(model);
  forwardKinematics(model, data, model.nominal_configuration);
  updateFramePlacements(model, data);
  const Eigen::Vector3d p_ft = data.frame_placement[robot.ftFrame()].translation;
  const Eigen::Vector3d p_ee = data.frame_placement[robot.eeFrame()].translation;
  ASSERT_GT((p_ee - p_ft).norm(), 0.05);  // the tool is 8 cm long

  const Eigen::Vector3d f(-12.0, 3.0, 5.0);
  const Eigen::Vector3d d(0.0, 0.004, -0.01);  // the contact 1 cm below the tool point
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d::Zero().eval(), d}) {
    RobotStateSample s;
    s.seq = 1;
    s.setJoints(model.nq);
    s.q = model.nominal_configuration;
    s.ft_force = f;
    s.ft_torque = (p_ee + offset - p_ft).cross(f);  // a force at p_ee + offset, about the sensor
    FixedState state(s);
    StateEstimator estimator(model, robot.eeFrame(), {}, robot.ftFrame(), ToolLoad{}, 100 * kMs);
    ASSERT_EQ(estimator.update(state, 0), StateStatus::kFresh);
    const MeasuredState& m = estimator.state();
    EXPECT_LT((m.contact_force - f).norm(), 1e-12);
    EXPECT_LT((m.contact_torque - s.ft_torque).norm(), 1e-12);  // still about the sensor
    EXPECT_LT((m.contact_torque_tool - offset.cross(f)).norm(), 1e-12) << offset.transpose();
  }
}

ReceivedTarget twisting(std::uint64_t seq, double angle, std::uint64_t paired, TimeNs now) {
  ReceivedTarget r;
  r.received = now;
  TargetSample& s = r.sample;
  s.seq = seq;
  s.stamp_ns = now;
  s.clutch_engaged = true;
  s.x_d = Eigen::Vector3d(0.5, 0.0, 0.5);
  s.has_orientation = true;
  s.orientation_d = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  s.omega_d = Eigen::Vector3d(0.0, 0.0, 1.0);
  s.energy.session = 77;
  s.energy.paired_session = paired;
  return r;
}

TEST(GovernorRotation, TheOrientationTargetTurnsAgainstTheTorqueOnlyAsFarAsTheBudget) {
  SafetySettings safety;
  safety.resume_blend_s = 0.0;
  TwoPortSettings two_port = robotTwoPortDefaults();
  two_port.reserve_j = 0.01;
  const TargetPassivity passivity{PassivityLayer::kTwoPort, two_port, 0.0025};
  for (const double torque : {0.0, -2.0}) {
    SCOPED_TRACE(::testing::Message() << "torque " << torque << " N m");
    TargetGovernor governor(safety, true, Eigen::Matrix3d::Identity(), passivity);
    const std::uint64_t own = governor.energyPacket().session;
    const Eigen::Vector3d tau(0.0, 0.0, torque);
    // 1 rad/s about z for 100 ms; the operator credits nothing.
    TimeNs now = 0;
    const AppliedTarget* applied = nullptr;
    for (int k = 0; k <= 40; ++k) {
      const ReceivedTarget r = twisting(k + 1, 0.0025 * k, k == 0 ? 0 : own, now);
      applied = &governor.update(&r, HoldReason::kNone, now, r.sample.x_d, YawFrame{},
                                 Eigen::Vector3d::Zero(), tau);
      now += 2500 * 1000;
    }
    const Eigen::Vector3d theta = applied->state.extras.theta_d;
    if (torque == 0.0) {
      // Nothing resists: the operator's orientation as sent, 0.1 rad about z.
      EXPECT_LT((theta - Eigen::Vector3d(0, 0, 0.1)).norm(), 1e-12);
      EXPECT_FALSE(applied->passivity_limited);
    } else {
      // 10 mJ against 2 N m: 5 mrad, and the slowed target's angular velocity is nothing.
      EXPECT_NEAR(theta.z(), 0.005, 1e-9);
      EXPECT_NEAR(applied->state.extras.omega_d.z(), 0.0, 1e-9);
      EXPECT_TRUE(applied->passivity_limited);
    }
    const EnergyPacket p = governor.energyPacket();
    EXPECT_NEAR(p.energy_rot_out[2], torque == 0.0 ? 0.0 : 0.01, 1e-12);
    EXPECT_EQ(p.energy_out[0] + p.energy_out[1] + p.energy_out[2], 0.0);  // no force: no energy
  }
}

}  // namespace
}  // namespace tether
