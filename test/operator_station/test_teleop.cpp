#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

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
    Eigen::Vector3d f = 5.0 * v + Eigen::Vector3d(0.0, 0.0, 1.0);  // + a constant z force
    return f;
  };
  auto velocity = [dt](int k) {
    const double t = k * dt;
    return Eigen::Vector3d(0.1 * std::sin(2 * M_PI * t), 0.05 * std::cos(3 * t), 0.0);
  };
  PassivityController observer_only(dt, 0.0, PassivityMethod::kObserveOnly);
  PassivityController bounding(dt, 0.0);  // energy bounding: no damping cap needed
  PassivityController damper(dt, 1000.0, PassivityMethod::kCappedDamper);
  double min_bounding = 0.0, min_damper = 0.0, independent = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d v = velocity(k);
    const Eigen::Vector3d wanted = active_force(v);
    EXPECT_EQ(observer_only.update(wanted, v), wanted);
    const Eigen::Vector3d f = bounding.update(wanted, v);
    independent -= dt * f.dot(v);
    min_bounding = std::min(min_bounding, bounding.energy());
    EXPECT_LT((f - (wanted - bounding.damping() * v)).norm(), 1e-12);
    EXPECT_LE(f.norm(), wanted.norm() + 1e-12);  // the magnitude never grows
    EXPECT_NEAR(f.z(), 1.0, 1e-12);              // the component across v is left alone
    damper.update(wanted, v);
    min_damper = std::min(min_damper, damper.energy());
  }
  // Without control the port would have produced 5 * integral |v|^2 dt of energy (the z force
  // does no work: v_z = 0).
  double expected = 0.0;
  for (int k = 0; k < 3000; ++k) expected -= 5.0 * velocity(k).squaredNorm() * dt;
  EXPECT_NEAR(observer_only.energy(), expected, 1e-12);
  EXPECT_LT(observer_only.energy(), -0.01);
  // Energy bounding: the port never releases anything (E starts at 0), and the energy it kept
  // from the hand is exactly what the active force would have released.
  EXPECT_GE(min_bounding, -1e-12);
  EXPECT_NEAR(bounding.energy(), independent, 1e-12);
  EXPECT_NEAR(bounding.dissipated(), -expected, 1e-9);
  EXPECT_GT(bounding.activeTicks(), 2900u);
  // A generous damper cap also keeps up with this mild source.
  EXPECT_GE(min_damper, -1e-12);
}

/// A device (handle and hand, mass m) pushed by the hand's spring toward a goal 2 cm inside a
/// virtual wall at x = 0 that the device renders from the position delay_ticks ago (the delayed
/// feedback of teleoperation), through a passivity controller. Semi-implicit Euler.
struct WallRun {
  double min_energy = 0.0;   // the controller's observed energy
  double independent = 0.0;  // -sum dT f . v of the commanded force, recomputed here
  double max_change = 0.0;   // max |f_commanded - f_wanted|
  double max_growth = 0.0;   // max |f_commanded| - |f_wanted|
  int separations = 0;       // leaving the wall after the first contact
  double final_x = 0.0, final_v = 0.0, late_max_x = 0.0;
  std::uint64_t active_ticks = 0;
};
WallRun runDelayedWall(PassivityController& pc, int delay_ticks, double seconds) {
  const double dt = 1e-3, m = 0.65, b_device = 2.0, k_hand = 250.0, b_hand = 12.0, goal = 0.02,
               k_wall = 2000.0;
  std::vector<double> history(static_cast<std::size_t>(delay_ticks) + 1, -0.02);
  double x = -0.02, v = 0.0;
  WallRun r;
  bool touched = false, inside = false;
  const int n = static_cast<int>(seconds / dt);
  for (int k = 0; k < n; ++k) {
    history[static_cast<std::size_t>(k) % history.size()] = x;  // x(k)
    const double x_delayed = history[static_cast<std::size_t>(k + 1) % history.size()];
    const Eigen::Vector3d wanted(-k_wall * std::max(0.0, k >= delay_ticks ? x_delayed : -1.0), 0,
                                 0);
    const Eigen::Vector3d vel(v, 0, 0);
    const Eigen::Vector3d f = pc.update(wanted, vel);
    r.independent -= dt * f.dot(vel);
    r.min_energy = std::min(r.min_energy, pc.energy());
    r.max_change = std::max(r.max_change, (f - wanted).norm());
    r.max_growth = std::max(r.max_growth, f.norm() - wanted.norm());
    const double hand = k_hand * (goal - x) - b_hand * v;
    v += dt * (f.x() + hand - b_device * v) / m;
    x += dt * v;
    if (x > 0 && !inside) touched = true;
    if (x <= 0 && inside && touched) ++r.separations;
    inside = x > 0;
    if (k > n - 1000) r.late_max_x = std::max(r.late_max_x, std::abs(x));
  }
  r.final_x = x;
  r.final_v = v;
  r.active_ticks = pc.activeTicks();
  return r;
}

TEST(PassivityController, EnergyBoundingKeepsADelayedWallPassive) {
  // 50 ms of delay on a 2 kN/m wall: the port is strongly active without control.
  PassivityController observer(1e-3, 0.0, PassivityMethod::kObserveOnly);
  const WallRun off = runDelayedWall(observer, 50, 5.0);
  EXPECT_LT(off.min_energy, -0.05);                        // released clearly more than it absorbed
  EXPECT_GT(off.separations, 10);                          // bounces off the wall again and again
  EXPECT_GT(off.late_max_x, 0.02);                         // and keeps oscillating
  EXPECT_NEAR(observer.energy(), off.independent, 1e-12);  // the observer: -sum dT f . v

  // The classic damper capped at the device's 20 N s/m cannot dissipate the deficit.
  PassivityController damper(1e-3, 20.0, PassivityMethod::kCappedDamper);
  const WallRun capped = runDelayedWall(damper, 50, 5.0);
  EXPECT_LT(capped.min_energy, -0.01);

  PassivityController bounding(1e-3, 20.0);
  const WallRun on = runDelayedWall(bounding, 50, 5.0);
  EXPECT_GE(on.min_energy, -1e-9);  // at every tick
  EXPECT_NEAR(bounding.energy(), on.independent, 1e-9);
  EXPECT_LE(on.max_growth, 1e-12);  // the rendered force's magnitude never grows
  EXPECT_GT(on.active_ticks, 0u);
  EXPECT_LE(on.separations, 1);
  // It settles at the static equilibrium k_hand (goal - x) = k_wall x = 2.22 mm (a residual
  // chatter of about 0.1 mm is left: the bound acts on the delayed wall's small oscillation).
  EXPECT_NEAR(on.final_x, 250.0 * 0.02 / (250.0 + 2000.0), 2e-4);
  EXPECT_LT(on.late_max_x, 0.003);  // without the layer: 0.17 m
  EXPECT_LT(std::abs(on.final_v), 0.01);
}

TEST(PassivityController, LeavesAPassiveWallUnchanged) {
  // The same wall without delay: exactly passive in discrete time (the force of a monotonic
  // spring at x(k) = x(k-1) + dT v(k) stores at least the spring's energy), so the controller
  // must never act.
  PassivityController bounding(1e-3, 20.0);
  const WallRun r = runDelayedWall(bounding, 0, 5.0);
  EXPECT_EQ(r.active_ticks, 0u);
  EXPECT_LE(r.max_change, 1e-12);
  EXPECT_GE(r.min_energy, 0.0);
  EXPECT_NEAR(r.final_x, 250.0 * 0.02 / (250.0 + 2000.0), 1e-4);
}

TEST(PassivityController, StaysInactiveOnAPassiveSpring) {
  const double dt = 1e-3;
  PassivityController controller(dt, 1000.0);
  PassivityController damper(dt, 1000.0, PassivityMethod::kCappedDamper);
  // A virtual spring at the origin sampled along an analytic motion: passive, energy only ever
  // stored and returned.
  for (int k = 0; k < 5000; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d x(0.02 * std::sin(2 * M_PI * t), 0, 0),
        v(0.02 * 2 * M_PI * std::cos(2 * M_PI * t), 0, 0);
    controller.update(-200.0 * x, v);
    damper.update(-200.0 * x, v);
  }
  EXPECT_LT(controller.activeTicks(), 50u);  // only discretization residue
  EXPECT_LT(controller.dissipated(), 1e-4);
  EXPECT_LT(damper.dissipated(), 1e-4);
}

TEST(PassivityController, RejectsBadParameters) {
  EXPECT_THROW(PassivityController(0.0, 20.0), std::invalid_argument);
  EXPECT_THROW(PassivityController(1e-3, -1.0), std::invalid_argument);
  EXPECT_STREQ(toString(PassivityMethod::kEnergyBounding), "energy bounding");
}

}  // namespace
}  // namespace tether
