#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "common/rotations.hpp"
#include "operator_station/teleop/clutch.hpp"
#include "operator_station/teleop/force_rendering.hpp"
#include "operator_station/teleop/position_coupling.hpp"

namespace tether {
namespace {

TEST(Clutch, HoldAndToggleModes) {
  ClutchState hold(ClutchMode::kHold);
  EXPECT_TRUE(hold.update(true));
  EXPECT_TRUE(hold.justEngaged());
  EXPECT_TRUE(hold.update(true));
  EXPECT_FALSE(hold.justEngaged());
  EXPECT_FALSE(hold.update(false));
  EXPECT_TRUE(hold.justReleased());

  ClutchState toggle(ClutchMode::kToggle);
  EXPECT_TRUE(toggle.update(true));   // press: in
  EXPECT_TRUE(toggle.update(true));   // still held: stays in
  EXPECT_TRUE(toggle.update(false));  // release: stays in
  EXPECT_FALSE(toggle.update(true));  // press again: out
  EXPECT_TRUE(toggle.justReleased());
  EXPECT_FALSE(toggle.update(false));
  toggle.update(true);
  toggle.release();
  EXPECT_FALSE(toggle.engaged());
}

TEST(PositionCoupling, ReanchoringOnClutchInNeverMakesTheTargetJump) {
  CouplingParameters p;
  p.scale = 3.0;
  PositionCoupling coupling(p);
  ClutchState clutch;
  coupling.reset(Eigen::Vector3d(0.6, 0.0, 0.5));
  // Engaged: device moves +2 cm in x; clutch out: device moves back -5 cm; clutch in: moves +1 cm
  // in y.
  struct Phase {
    bool button;
    Eigen::Vector3d velocity;
    int ticks;
  };
  const Phase phases[] = {
      {true, {0.02, 0, 0}, 1000}, {false, {-0.05, 0, 0}, 1000}, {true, {0, 0.01, 0}, 1000}};
  const double dt = 1e-3;
  Eigen::Vector3d x_h = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous = coupling.target().x_d;
  double max_step = 0.0;
  for (const Phase& phase : phases) {
    for (int k = 0; k < phase.ticks; ++k) {
      x_h += phase.velocity * dt;
      const bool engaged = clutch.update(phase.button);
      if (clutch.justEngaged()) coupling.engage(x_h, Eigen::Vector3d::Zero());
      const TargetRobotFrame& target = coupling.update(x_h, phase.velocity, engaged);
      max_step = std::max(max_step, (target.x_d - previous).norm());
      previous = target.x_d;
      if (!engaged) {
        EXPECT_EQ(target.v_d, Eigen::Vector3d::Zero());
      }
    }
  }
  // The target moved only while engaged, scale x device motion, never more per tick. The device
  // motion within the tick that engages is the anchor, so each phase transmits ticks - 1 steps.
  EXPECT_LE(max_step, 3.0 * 0.02 * dt + 1e-12);
  EXPECT_LT((coupling.target().x_d - Eigen::Vector3d(0.6 + 3 * 0.02 * 0.999, 3 * 0.01 * 0.999, 0.5))
                .norm(),
            1e-12);
  EXPECT_LT((coupling.target().v_d - Eigen::Vector3d(0, 3 * 0.01, 0)).norm(), 1e-12);
}

TEST(PositionCoupling, EndEffectorReanchorAndWorkspaceLimits) {
  CouplingParameters p;
  p.reanchor = ReanchorSource::kEndEffector;
  p.target_max_robot = Eigen::Vector3d(0.7, 1.0, 1.5);
  PositionCoupling coupling(p);
  coupling.reset(Eigen::Vector3d(0.6, 0, 0.5));
  coupling.engage(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.65, 0.1, 0.4));
  TargetRobotFrame t = coupling.update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), true);
  EXPECT_LT((t.x_d - Eigen::Vector3d(0.65, 0.1, 0.4)).norm(), 1e-15);
  t = coupling.update(Eigen::Vector3d(0.2, 0.01, 0), Eigen::Vector3d(1, 1, 0), true);
  EXPECT_DOUBLE_EQ(t.x_d.x(), 0.7);  // clamped
  EXPECT_TRUE(t.limited);
  EXPECT_EQ(t.v_d.x(), 0.0);  // no velocity into the limit
  EXPECT_EQ(t.v_d.y(), 1.0);
}

TEST(FrameTransforms, DeviceToRobotToWorldAndBackWithRandomYaw) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), u(-1, 1);
  for (int i = 0; i < 100; ++i) {
    Transform base;
    base.rotation =
        eulerZyxToRotation<double>(Eigen::Vector3d(angle(rng), 0.1 * u(rng), 0.1 * u(rng)));
    base.translation = {u(rng), u(rng), 0.5 + 0.1 * u(rng)};
    const Transform T_wr = yawFrame(base);
    const Eigen::Matrix3d R_rh = eulerZyxToRotation<double>(Eigen::Vector3d(angle(rng), 0, 0));
    const Eigen::Vector3d p_r(u(rng), u(rng), u(rng)), v_h(u(rng), u(rng), u(rng));
    EXPECT_LT((worldToRobotPoint(T_wr, robotToWorldPoint(T_wr, p_r)) - p_r).norm(), 1e-14);
    EXPECT_LT((worldToDeviceVector(T_wr, R_rh, deviceToWorldVector(T_wr, R_rh, v_h)) - v_h).norm(),
              1e-14);
    // Lengths and the vertical survive: F_r and F_h differ from F_w by a yaw only.
    const Eigen::Vector3d v_w = deviceToWorldVector(T_wr, R_rh, v_h);
    EXPECT_NEAR(v_w.norm(), v_h.norm(), 1e-14);
    EXPECT_NEAR(v_w.z(), v_h.z(), 1e-14);
    // The F_r origin sits on the ground under the base.
    EXPECT_LT((robotToWorldPoint(T_wr, Eigen::Vector3d::Zero()) -
               Eigen::Vector3d(base.translation.x(), base.translation.y(), 0))
                  .norm(),
              1e-15);
  }
  // A concrete case: robot facing +y (yaw 90 deg), device pushed forward (+x_h) moves the target
  // +y_w.
  Transform base;
  base.rotation = eulerZyxToRotation<double>(Eigen::Vector3d(M_PI / 2, 0, 0));
  const Eigen::Vector3d v_w =
      deviceToWorldVector(yawFrame(base), Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0));
  EXPECT_LT((v_w - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
}

ForceRenderingParameters renderingForTests() {
  ForceRenderingParameters p;
  p.scale = 1.0;
  p.lowpass_cutoff_hz = 0.0;
  p.deadband_n = 0.0;
  p.max_force_n = 10.0;
  p.engage_below_n = 1.0;
  p.ramp_s = 0.5;
  p.feedback_timeout_s = 0.1;
  p.fade_s = 0.2;
  return p;
}

TEST(ForceRenderer, EngagesOnlyAtSmallForceThenRampsLinearly) {
  ForceRenderer r(renderingForTests());
  const double dt = 1e-3;
  // A large force at start-up is not rendered, however long it lasts.
  for (int k = 0; k < 500; ++k)
    EXPECT_EQ(r.update(dt, Eigen::Vector3d(5, 0, 0), 0.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(r.state(), RenderingState::kWaitingForSmallForce);
  r.update(dt, Eigen::Vector3d(0.5, 0, 0), 0.0);  // small: starts the ramp
  EXPECT_EQ(r.state(), RenderingState::kRamping);
  for (int k = 0; k < 250; ++k) r.update(dt, Eigen::Vector3d(4, 0, 0), 0.0);
  EXPECT_NEAR(r.gain(), 0.5, 1e-9);  // 250 ticks of 1 ms into a 0.5 s ramp
  EXPECT_NEAR(r.output().x(), 2.0, 1e-9);
  for (int k = 0; k < 300; ++k) r.update(dt, Eigen::Vector3d(4, 0, 0), 0.0);
  EXPECT_EQ(r.state(), RenderingState::kActive);
  EXPECT_NEAR(r.output().x(), 4.0, 1e-12);
}

TEST(ForceRenderer, SaturatesDeadbandsAndFilters) {
  ForceRenderingParameters p = renderingForTests();
  p.engage_below_n = 100.0;
  p.ramp_s = 1e-3;
  p.deadband_n = 0.5;
  ForceRenderer r(p);
  for (int k = 0; k < 5; ++k) r.update(1e-3, Eigen::Vector3d(30, 40, 0), 0.0);
  EXPECT_NEAR(r.output().norm(), 10.0, 1e-12);  // saturated at the device's limit, direction kept
  EXPECT_NEAR(r.output().x() / r.output().y(), 0.75, 1e-12);
  r.update(1e-3, Eigen::Vector3d(0.3, 0, 0), 0.0);
  EXPECT_EQ(r.output(), Eigen::Vector3d::Zero());  // inside the deadband
  r.update(1e-3, Eigen::Vector3d(2.5, 0, 0), 0.0);
  EXPECT_NEAR(r.output().x(), 2.0, 1e-12);  // deadband subtracted: continuous at its edge

  p.deadband_n = 0.0;
  p.lowpass_cutoff_hz = 10.0;
  ForceRenderer filtered(p);
  filtered.update(1e-3, Eigen::Vector3d::Zero(), 0.0);
  filtered.update(1e-3, Eigen::Vector3d::Zero(), 0.0);
  double x = 0.0;
  for (int k = 0; k < 16; ++k) x = filtered.update(1e-3, Eigen::Vector3d(1, 0, 0), 0.0).x();
  // First-order low-pass: 1 - exp(-2 pi fc t) after t = 16 ms.
  EXPECT_NEAR(x, 1.0 - std::exp(-2 * M_PI * 10.0 * 0.016), 1e-12);
}

TEST(ForceRenderer, WatchdogFadesToZeroAndRequiresARampAgain) {
  ForceRenderer r(renderingForTests());
  for (int k = 0; k < 1000; ++k) r.update(1e-3, Eigen::Vector3d(0.8, 0, 0), 0.0);
  ASSERT_EQ(r.state(), RenderingState::kActive);
  // Feedback stops: the age grows past the 0.1 s deadline.
  double age = 0.0;
  int fade_ticks = 0;
  while (age <= 0.1) {
    age += 1e-3;
    r.update(1e-3, Eigen::Vector3d(0.8, 0, 0), age);
  }
  EXPECT_EQ(r.state(), RenderingState::kFading);
  double previous = r.output().x();
  while (r.state() == RenderingState::kFading) {
    age += 1e-3;
    const double x = r.update(1e-3, Eigen::Vector3d(0.8, 0, 0), age).x();
    EXPECT_LE(x, previous);
    previous = x;
    ++fade_ticks;
  }
  EXPECT_NEAR(fade_ticks, 200, 1);  // fade_s = 0.2 s
  EXPECT_EQ(r.output(), Eigen::Vector3d::Zero());
  EXPECT_EQ(r.state(), RenderingState::kWaitingForFeedback);
  r.update(1e-3, Eigen::Vector3d(0.8, 0, 0), 0.0);  // feedback back: ramps in again, no step
  r.update(1e-3, Eigen::Vector3d(0.8, 0, 0), 0.0);
  EXPECT_LT(r.output().x(), 0.01);
}

TEST(ForceRenderer, ADropoutDuringASteadyPushReEngagesThroughTheRampAlone) {
  ForceRenderingParameters p = renderingForTests();
  ForceRenderer r(p);
  for (int k = 0; k < 1000; ++k) r.update(1e-3, Eigen::Vector3d(0.8, 0, 0), 0.0);
  ASSERT_EQ(r.state(), RenderingState::kActive);
  // A steady push far above engage_below_n, then a dropout long enough to fade out completely.
  const Eigen::Vector3d push(3.0 * p.engage_below_n, 0, 0);
  for (int k = 0; k < 500; ++k) r.update(1e-3, push, 0.0);
  double age = 0.0;
  while (r.state() != RenderingState::kWaitingForFeedback) {
    age += 1e-3;
    r.update(1e-3, push, age);
  }
  EXPECT_EQ(r.output(), Eigen::Vector3d::Zero());
  // Feedback back: the force ramps in over ramp_s, monotonically, without waiting for it to drop.
  double previous = 0.0;
  int ticks = 0;
  while (r.gain() < 1.0 && ticks < 10000) {
    const double x = r.update(1e-3, push, 0.0).x();
    EXPECT_GE(x, previous);
    EXPECT_LE(x - previous, push.x() * 1e-3 / p.ramp_s + 1e-9);  // no step
    previous = x;
    ++ticks;
  }
  EXPECT_NEAR(ticks, p.ramp_s / 1e-3, 2);
  EXPECT_EQ(r.state(), RenderingState::kActive);
  // A short dropout (shorter than the fade): back to full from where the fade had got to.
  for (int k = 0; k < 150; ++k) r.update(1e-3, push, 0.2 + k * 1e-3);
  const double faded = r.gain();
  EXPECT_GT(faded, 0.0);
  EXPECT_LT(faded, 1.0);
  r.update(1e-3, push, 0.0);  // the fade's last step, then the ramp takes over
  EXPECT_EQ(r.state(), RenderingState::kRamping);
  EXPECT_NEAR(r.gain(), faded - 1e-3 / p.fade_s, 1e-9);
  r.update(1e-3, push, 0.0);
  EXPECT_NEAR(r.gain(), faded - 1e-3 / p.fade_s + 1e-3 / p.ramp_s, 1e-9);
}

TEST(ForceRenderer, NonFiniteForcesNeverReachTheOutput) {
  ForceRenderingParameters p = renderingForTests();
  ForceRenderer r(p);
  for (int k = 0; k < 1000; ++k) r.update(1e-3, Eigen::Vector3d(0.5, 0, 0), 0.0);
  r.update(1e-3, Eigen::Vector3d(NAN, 0, 0), 0.0);
  r.update(1e-3, Eigen::Vector3d(INFINITY, 0, 0), 0.0);
  EXPECT_TRUE(r.output().allFinite());
  EXPECT_NEAR(r.output().x(), 0.5, 1e-12);  // held the last good value
  EXPECT_EQ(r.nonFiniteInputs(), 2u);
}

TEST(PassivityController, KeepsTheObservedEnergyNonNegativeAgainstAnActiveSignal) {
  const double dt = 1e-3;
  // An active rendering: the device force pushes along the handle velocity (negative damping),
  // so the port produces energy.
  auto active_force = [](const Eigen::Vector3d& v) {
    Eigen::Vector3d f = 5.0 * v;
    return f;
  };
  PassivityController observer_only(dt, 0.0);  // a cap of zero: observes, never acts
  PassivityController controller(dt, 1000.0);
  double min_energy_controlled = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d v(0.1 * std::sin(2 * M_PI * t), 0.05 * std::cos(3 * t), 0.0);
    observer_only.update(active_force(v), v);
    const Eigen::Vector3d f = controller.update(active_force(v), v);
    min_energy_controlled = std::min(min_energy_controlled, controller.energy());
    if (controller.damping() > 0) {
      EXPECT_LT((f - (active_force(v) - controller.damping() * v)).norm(), 1e-12);
    }
  }
  // Without control the port would have produced 5 * integral |v|^2 dt of energy.
  double expected = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d v(0.1 * std::sin(2 * M_PI * t), 0.05 * std::cos(3 * t), 0.0);
    expected -= 5.0 * v.squaredNorm() * dt;
  }
  EXPECT_NEAR(observer_only.energy(), expected, 1e-12);
  EXPECT_LT(observer_only.energy(), -0.01);
  EXPECT_GE(min_energy_controlled, -1e-12);
  EXPECT_GT(controller.activeTicks(), 2000u);
  EXPECT_NEAR(controller.dissipated(), -expected, 1e-3);
}

TEST(PassivityController, StaysInactiveOnAPassiveSpring) {
  const double dt = 1e-3;
  PassivityController controller(dt, 1000.0);
  // A virtual spring at the origin: passive, energy only ever stored and returned.
  for (int k = 0; k < 5000; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d x(0.02 * std::sin(2 * M_PI * t), 0, 0),
        v(0.02 * 2 * M_PI * std::cos(2 * M_PI * t), 0, 0);
    controller.update(-200.0 * x, v);
  }
  EXPECT_LT(controller.activeTicks(), 50u);  // only discretization residue
  EXPECT_LT(controller.dissipated(), 1e-4);
}

}  // namespace
}  // namespace tether
