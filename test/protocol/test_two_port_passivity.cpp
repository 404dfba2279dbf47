// The two-port passivity layer (protocol/two_port_passivity.hpp) on synthetic signals: the
// observers against analytic integrals, the two ports' signs against each other, a delayed
// virtual wall (50 ms, 200 ms) whose channel never creates energy while the same loop without the
// layer grows unstable, exact accounting under loss, reordering and duplication, the pairing of
// sessions, the rate cap against a hostile peer, and the drift's return in free space.

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "protocol/two_port_passivity.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

EnergyPacket packetWith(std::uint64_t session, std::uint64_t paired, double e_x,
                        double e_yz = 0.0) {
  EnergyPacket p;
  p.session = session;
  p.paired_session = paired;
  p.energy_in = {e_x, e_yz, e_yz};
  return p;
}

/// Pairs a robot port with an operator session and credits it `energy` J on x (slowly enough for
/// the rate cap).
void creditRobot(RobotPortPassivity& robot, double energy, TimeNs& now) {
  const std::uint64_t op = 77;
  robot.receive(packetWith(op, robot.peer().ownSession(), 0.0), now);
  now += 10 * kNsPerSecond;
  robot.receive(packetWith(op, robot.peer().ownSession(), energy), now);
}

TEST(TwoPortPassivity, RobotObserverMatchesTheAnalyticIntegralsOfASpring) {
  // x_md = X sin(w t) against a spring f = -k x: the port gives out k X^2 / 2 on every quarter
  // cycle that compresses it and takes the same back on the next: N cycles out N k X^2, in alike.
  TwoPortSettings s;
  s.reserve_j = 0.0;
  s.drift_gain_per_s = 0.0;
  RobotPortPassivity robot(s, 11);
  TimeNs now = 0;
  creditRobot(robot, 1e3, now);
  const double X = 0.02, k = 2000.0, w = 2.0 * std::numbers::pi, dt = 1e-4;
  const int cycles = 3;
  const int steps = static_cast<int>(std::lround(cycles * 1.0 / dt));
  robot.restart(Eigen::Vector3d::Zero());
  for (int n = 1; n <= steps; ++n) {
    const double t = n * dt;
    // The force measured at the start of the step (the port pairs f(k) with the step it starts).
    const double x_prev = X * std::sin(w * (t - dt));
    const Eigen::Vector3d f(-k * x_prev, 0.0, 0.0);
    const RobotPortTick tick = robot.update(Eigen::Vector3d(X * std::sin(w * t), 0.0, 0.0),
                                            Eigen::Vector3d::Zero(), f, dt);
    ASSERT_FALSE(tick.limited) << t;
  }
  const double expected = cycles * k * X * X;  // 2.4 J
  EXPECT_NEAR(robot.energy().out()(0), expected, 2e-3 * expected);
  EXPECT_NEAR(robot.energy().in()(0), expected, 2e-3 * expected);
  EXPECT_EQ(robot.energy().out()(1), 0.0);
  // The applied target followed the operator's exactly: nothing was cut.
  EXPECT_NEAR(robot.appliedTarget().x(), X * std::sin(w * steps * dt), 1e-12);
}

TEST(TwoPortPassivity, OperatorAndRobotPortsMirrorEachOtherWithoutDelay) {
  // The same force and motion at both ports (no delay, nothing cut): what goes into the channel at
  // one port leaves it at the other, tick by tick, to rounding.
  TwoPortSettings s;
  s.reserve_j = 0.0;
  s.drift_gain_per_s = 0.0;
  RobotPortPassivity robot(s, 21);
  OperatorPortPassivity op(s, 22);
  TimeNs now = 0;
  op.receive(packetWith(21, 22, 0.0), now);
  robot.receive(packetWith(22, 21, 0.0), now);
  now += 100 * kNsPerSecond;
  op.receive(packetWith(21, 22, 1e4, 1e4), now);
  robot.receive(packetWith(22, 21, 1e4, 1e4), now);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  robot.restart(x);
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d f(30 * u(rng), 10 * u(rng), 5 * u(rng));
    const Eigen::Vector3d dx(1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng));
    x += dx;
    const Eigen::Vector3d rendered = op.update(f, dx, 1e-3);
    ASSERT_EQ(rendered, f) << n;  // plenty of budget: the operator's force is not touched
    robot.update(x, Eigen::Vector3d::Zero(), f, 1e-3);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(op.energy().in()(i), robot.energy().out()(i), 1e-9) << i;
    EXPECT_NEAR(op.energy().out()(i), robot.energy().in()(i), 1e-9) << i;
    EXPECT_GT(op.energy().in()(i), 0.1);
  }
}

// ---- a delayed virtual wall ----

/// One axis: a hand (mass-spring-damper pulled toward a goal 5 cm beyond a wall at x = 0) holds
/// the operator's end; the robot (a mass on a PD to its applied target) meets the wall (10 kN/m);
/// both directions are delayed by a delay line with optional jitter and loss. 1 kHz both ends.
struct WallRun {
  double peak_first = 0.0, peak_last = 0.0;  // |x_hand - mean| peaks, first and last 4 s
  int separations = 0;                       // the robot left the wall after touching it
  double min_port_margin = std::numeric_limits<double>::infinity();  // budget - out, both ports
  double min_channel_energy = std::numeric_limits<double>::infinity();
  double max_force_first = 0.0, max_force_last = 0.0;  // |f_e| peaks, first and last 4 s
  double hand_dissipated = 0.0;                        // the hand's damper: integral of b_h v_h^2
  double margin = 0.0;                                 // what the operator port credited of it
};

struct Flight {
  TimeNs due;
  double value;
  EnergyPacket energy;
};

WallRun runWall(double delay_s, bool two_port, double jitter_s = 0.0, double loss = 0.0,
                double seconds = 12.0) {
  TwoPortSettings s;
  RobotPortPassivity robot(s, 101);
  // Scales 1: the hand's damping (5 N s/m) is the arm the layer credits 3 N s/m of.
  OperatorPortPassivity op(s, 202, 1.0);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double dt = 1e-3;
  const TimeNs dt_ns = kMs;
  auto delayOf = [&]() {
    return static_cast<TimeNs>((delay_s + jitter_s * (2 * u(rng) - 1)) * 1e9);
  };
  std::deque<Flight> up, down;  // in send order; delivered when due (reordering allowed)
  // Hand.
  const double m_h = 2.0, k_h = 200.0, b_h = 5.0, goal = 0.05;
  double x_h = -0.05, v_h = 0.0;
  // Robot.
  const double m_r = 1.0, k_r = 2000.0, d_r = 60.0, k_w = 1e4, b_w = 20.0;
  double x_r = -0.05, v_r = 0.0;
  double x_md = x_h, f_rendered_wanted = 0.0, f_e = 0.0;
  double x_prev_h = x_h;
  bool touched = false, apart = true;
  WallRun run;
  const int steps = static_cast<int>(seconds / dt);
  std::vector<double> hand(static_cast<std::size_t>(steps));
  for (int n = 0; n < steps; ++n) {
    const TimeNs now = n * dt_ns;
    // Deliveries.
    for (auto it = down.begin(); it != down.end();) {
      if (it->due > now) {
        ++it;
        continue;
      }
      f_rendered_wanted = it->value;  // newest delivered wins (the sample carries the force)
      if (two_port) op.receive(it->energy, now);
      it = down.erase(it);
    }
    for (auto it = up.begin(); it != up.end();) {
      if (it->due > now) {
        ++it;
        continue;
      }
      x_md = it->value;
      if (two_port) robot.receive(it->energy, now);
      it = up.erase(it);
    }
    // Operator port: the force on the hand (robot units, scale 1), the hand's motion.
    const double dx_h = x_h - x_prev_h;
    x_prev_h = x_h;
    double f_hand = f_rendered_wanted;
    if (two_port) {
      f_hand =
          op.update(Eigen::Vector3d(f_rendered_wanted, 0, 0), Eigen::Vector3d(dx_h, 0, 0), dt, true)
              .x();
    }
    const double a_h = (k_h * (goal - x_h) - b_h * v_h + f_hand) / m_h;
    run.hand_dissipated += b_h * v_h * v_h * dt;
    v_h += a_h * dt;
    x_h += v_h * dt;
    if (u(rng) >= loss) up.push_back({now + delayOf(), x_h, op.packet()});
    // Robot port: the applied target, the robot's motion and the wall.
    double x_cmd = x_md;
    if (two_port) {
      x_cmd = robot
                  .update(Eigen::Vector3d(x_md, 0, 0), Eigen::Vector3d::Zero(),
                          Eigen::Vector3d(f_e, 0, 0), dt)
                  .x.x();
    }
    const double a_r = (k_r * (x_cmd - x_r) - d_r * v_r + f_e) / m_r;
    v_r += a_r * dt;
    x_r += v_r * dt;
    f_e = x_r > 0 ? -std::max(0.0, k_w * x_r + b_w * v_r) : 0.0;
    if (x_r > 0) {
      touched = true;
      apart = false;
    } else if (touched && !apart) {
      apart = true;
      ++run.separations;
    }
    if (u(rng) >= loss) down.push_back({now + delayOf(), f_e, robot.packet()});
    hand[static_cast<std::size_t>(n)] = x_h;
    const double t_now = n * dt;
    if (t_now >= 1.0 && t_now < 5.0) run.max_force_first = std::max(run.max_force_first, -f_e);
    if (t_now >= seconds - 4.0) run.max_force_last = std::max(run.max_force_last, -f_e);
    if (two_port) {
      // Each port releases no more than it may; the channel as a whole (both ends' counters at
      // this instant, their reserves counted in) never holds less than nothing.
      const double rob_raw = robot.peer().credited()(0) + robot.energy().kept()(0) + s.reserve_j -
                             robot.energy().out()(0);
      const double op_raw = op.peer().credited()(0) + op.energy().kept()(0) +
                            op.energy().margin()(0) + s.reserve_j - op.energy().out()(0);
      run.min_port_margin = std::min({run.min_port_margin, rob_raw, op_raw});
      // The channel with the hand: what came in, the reserves, and what the hand's damping
      // dissipated (the margin credited is at most that), never less than what went out.
      const double channel = op.energy().in()(0) + robot.energy().in()(0) + 2 * s.reserve_j +
                             op.energy().margin()(0) - op.energy().out()(0) -
                             robot.energy().out()(0);
      run.min_channel_energy = std::min(run.min_channel_energy, channel);
    }
  }
  auto peak = [&](double t0, double t1) {
    const auto a = static_cast<std::size_t>(t0 / dt), b = static_cast<std::size_t>(t1 / dt);
    double mean = 0.0;
    for (std::size_t i = a; i < b; ++i) mean += hand[i];
    mean /= static_cast<double>(b - a);
    double p = 0.0;
    for (std::size_t i = a; i < b; ++i) p = std::max(p, std::abs(hand[i] - mean));
    return p;
  };
  run.margin = op.energy().margin()(0);
  run.peak_first = peak(1.0, 5.0);
  run.peak_last = peak(seconds - 4.0, seconds);
  return run;
}

TEST(TwoPortPassivity, DelayedWallWithoutTheLayerGrowsUnstable) {
  // The control: the test can see instability. At 50 and 200 ms each way the loop bounces on the
  // wall and every bounce is harder than the last (the force grows by orders of magnitude).
  for (double delay : {0.05, 0.2}) {
    const WallRun off = runWall(delay, false);
    EXPECT_GE(off.separations, 5);
    EXPECT_GT(off.max_force_last, 1e3 * off.max_force_first);
  }
}

TEST(TwoPortPassivity, DelayedWallWithTheLayerKeepsBothPortsAndTheChannelPassive) {
  for (double delay : {0.05, 0.2}) {
    for (bool impaired : {false, true}) {
      SCOPED_TRACE(::testing::Message() << "delay " << delay << " s, impaired " << impaired);
      const WallRun on = runWall(delay, true, impaired ? 0.02 : 0.0, impaired ? 0.05 : 0.0);
      EXPECT_GE(on.min_port_margin, -1e-9);
      EXPECT_GE(on.min_channel_energy, -1e-9);
      // The arm's credit is real: below what the hand's damper dissipated, and not nothing.
      EXPECT_GT(on.margin, 0.0);
      EXPECT_LE(on.margin, on.hand_dissipated);
      // Bounded: the hand (pulled 5 cm into the wall) swings less than 12 cm, the contact force
      // stays below 100 N from start to end. (This hand is lightly damped, zeta 0.13, and nothing
      // shapes the target here: the energy-starved loop keeps a bounded limit cycle.)
      EXPECT_LT(std::max(on.peak_first, on.peak_last), 0.12);
      EXPECT_LT(std::max(on.max_force_first, on.max_force_last), 100.0);
    }
  }
}

// ---- accounting under loss, reordering and duplication ----

TEST(TwoPortPassivity, LostReorderedAndDuplicatedPacketsLeaveTheCreditExact) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // A sender's advertised energy: non-decreasing, random increments.
  std::vector<double> sent;
  double e = 0.0;
  for (int n = 0; n < 5000; ++n) {
    e += u(rng) < 0.3 ? 0.01 * u(rng) : 0.0;
    sent.push_back(e);
  }
  struct Arrival {
    double due_s;
    std::size_t index;
  };
  std::vector<Arrival> arrivals;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const bool tail = i + 200 >= sent.size();  // the last 200 arrive in order, none lost
    if (!tail && u(rng) < 0.3) continue;       // 30 % lost
    const double t = 1e-3 * static_cast<double>(i);
    arrivals.push_back({t + (tail ? 0.5 : 0.005 + 0.3 * u(rng)), i});
    if (!tail && u(rng) < 0.1) arrivals.push_back({t + 0.005 + 0.3 * u(rng), i});  // duplicate
  }
  std::sort(arrivals.begin(), arrivals.end(),
            [](const Arrival& a, const Arrival& b) { return a.due_s < b.due_s; });
  auto replay = [&](const std::vector<Arrival>& order) {
    PeerEnergy peer(1, 1e9);
    peer.receive(packetWith(2, 1, 0.0), 0);
    double previous = 0.0;
    std::size_t newest_sent = 0;
    for (const Arrival& a : order) {
      newest_sent = std::max(newest_sent, a.index);
      peer.receive(packetWith(2, 1, sent[a.index]), static_cast<TimeNs>(a.due_s * 1e9) + kMs);
      const double c = peer.credited()(0);
      EXPECT_GE(c, previous);           // never goes down
      EXPECT_LE(c, sent[newest_sent]);  // never more than was sent by then
      previous = c;
    }
    return peer.credited()(0);
  };
  const double in_order = replay(arrivals);
  EXPECT_EQ(in_order, sent.back());  // bit for bit: max() of the same doubles
  std::vector<Arrival> shuffled = arrivals;
  std::shuffle(shuffled.begin(), shuffled.end() - 200, rng);
  EXPECT_EQ(replay(shuffled), in_order);
}

TEST(TwoPortPassivity, SessionsPairBeforeAnyCreditAndANewPeerStartsFromNothing) {
  PeerEnergy peer(5, 100.0);
  // Counters that pair with another session of ours are not ours to use.
  EXPECT_EQ(peer.receive(packetWith(9, 4, 1.0), 0), EnergyCredit::kNewPeer);
  EXPECT_EQ(peer.receive(packetWith(9, 4, 2.0), kNsPerSecond), EnergyCredit::kUnpaired);
  EXPECT_EQ(peer.credited()(0), 0.0);
  EXPECT_EQ(peer.receive(packetWith(9, 5, 3.0), 2 * kNsPerSecond), EnergyCredit::kCredited);
  EXPECT_EQ(peer.credited()(0), 3.0);
  // A restarted peer (new session) counts from zero again: its old total is not kept.
  EXPECT_EQ(peer.receive(packetWith(10, 5, 0.5), 3 * kNsPerSecond), EnergyCredit::kNewPeer);
  EXPECT_EQ(peer.credited()(0), 0.0);
  EXPECT_EQ(peer.receive(packetWith(10, 5, 0.5), 4 * kNsPerSecond), EnergyCredit::kCredited);
  EXPECT_EQ(peer.credited()(0), 0.5);
  EXPECT_EQ(peer.peerChanges(), 2u);
  // Malformed energies are refused and change nothing.
  EnergyPacket bad = packetWith(10, 5, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(peer.receive(bad, 5 * kNsPerSecond), EnergyCredit::kMalformed);
  bad = packetWith(10, 5, -1.0);
  EXPECT_EQ(peer.receive(bad, 5 * kNsPerSecond), EnergyCredit::kMalformed);
  EXPECT_EQ(peer.receive(packetWith(0, 5, 1.0), 5 * kNsPerSecond), EnergyCredit::kMalformed);
  EXPECT_EQ(peer.credited()(0), 0.5);
  EXPECT_EQ(peer.malformed(), 3u);
}

TEST(TwoPortPassivity, AHostilePeersClaimReachesTheBudgetNoFasterThanTheRateCap) {
  PeerEnergy peer(5, 100.0);
  peer.receive(packetWith(9, 5, 0.0), 0);
  EXPECT_EQ(peer.receive(packetWith(9, 5, 1e6), kNsPerSecond / 2), EnergyCredit::kCapped);
  EXPECT_DOUBLE_EQ(peer.credited()(0), 50.0);  // 100 W x 0.5 s
  EXPECT_EQ(peer.receive(packetWith(9, 5, 1e6), kNsPerSecond), EnergyCredit::kCapped);
  EXPECT_DOUBLE_EQ(peer.credited()(0), 100.0);
  EXPECT_EQ(peer.capped(), 2u);
}

// ---- drift ----

TEST(TwoPortPassivity, DriftBuiltInContactReturnsInFreeSpaceWithinOneSecond) {
  TwoPortSettings s;  // gain 5 /s, at most 0.05 m/s, deadband 0.2 mm
  RobotPortPassivity robot(s, 31);
  TimeNs now = 0;
  robot.receive(packetWith(32, 31, 0.0), now);  // paired, no energy from the operator
  const double dt = 0.0025;
  robot.restart(Eigen::Vector3d::Zero());
  // In contact (50 N against +x) the operator's target moves 20 mm in: the robot may put in only
  // its reserve, 0.05 J, i.e. 1 mm; the compensation cannot push into the contact either.
  const Eigen::Vector3d f_contact(-50.0, 0.0, 0.0);
  for (int n = 1; n <= 200; ++n) {
    const Eigen::Vector3d x_md(0.02 * n / 200.0, 0.0, 0.0);
    robot.update(x_md, Eigen::Vector3d::Zero(), f_contact, dt);
    EXPECT_LE(robot.energy().out()(0), s.reserve_j + 1e-12);
  }
  EXPECT_NEAR(robot.appliedTarget().x(), s.reserve_j / 50.0, 1e-9);
  // Free space: the operator's target stays at 20 mm; the drift closes at 0.05 m/s, then
  // exponentially, monotonically, to the deadband within a second.
  const Eigen::Vector3d x_md(0.02, 0.0, 0.0);
  double previous = 0.019;
  double drift_at_1s = 0.0;
  for (int n = 1; n <= 600; ++n) {
    const RobotPortTick tick =
        robot.update(x_md, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), dt);
    ASSERT_LE(tick.drift.norm(), previous + 1e-15) << n;
    previous = tick.drift.norm();
    if (n == 400) drift_at_1s = tick.drift.norm();
  }
  EXPECT_LT(drift_at_1s, 1e-3);
  EXPECT_LE(previous, s.drift_deadband_m + 1e-12);
}

TEST(TwoPortPassivity, ReserveKeepsOwnInputOnlyWhileBelowItAndAdvertisesTheRest) {
  PortEnergy port(0.05);
  const Eigen::Array3d none = Eigen::Array3d::Zero();
  port.add(Eigen::Array3d(-0.03, 0.0, 0.0), none);  // out 0.03: 0.02 left of the reserve
  port.add(Eigen::Array3d(0.05, 0.0, 0.0), none);   // in 0.05: keeps 0.03, advertises 0.02
  EXPECT_NEAR(port.kept()(0), 0.03, 1e-15);
  EXPECT_NEAR(port.advertised()(0), 0.02, 1e-15);
  EXPECT_NEAR(port.available(none)(0), 0.05, 1e-15);
  EXPECT_EQ(port.in()(0), port.kept()(0) + port.advertised()(0));
}

}  // namespace
}  // namespace tether

namespace tether {
namespace {

// ---- the operator side: a steady force, the damper, the arm's margin ----

/// An operator port paired with a robot that has sent nothing: its budget is its reserve alone.
OperatorPortPassivity pairedOperator(const TwoPortSettings& s, double robot_per_hand = 1.0) {
  OperatorPortPassivity op(s, 31, robot_per_hand);
  op.receive(packetWith(32, 31, 0.0), 0);
  return op;
}

TEST(TwoPortOperatorSide, AForceHeldStillIsRenderedInFullWithNoBudgetAtAll) {
  TwoPortSettings s;
  s.reserve_j = 0.0;
  s.arm_damping_ns_per_m = 0.0;  // nothing credited at all
  OperatorPortPassivity op = pairedOperator(s);
  const Eigen::Vector3d f(-20.0, 5.0, 0.0);
  for (int n = 0; n < 2000; ++n) {
    ASSERT_EQ(op.update(f, Eigen::Vector3d::Zero(), 1e-3, true), f) << n;
  }
  // A give of the hand with nothing to release it from: the force on that axis is cut for that
  // tick only, and back in full on the next still tick (no fading, no slow recovery).
  const Eigen::Vector3d give(-1e-5, 0.0, 0.0);  // along f on x: it would release energy
  EXPECT_DOUBLE_EQ(op.update(f, give, 1e-3, true).x(), 0.0);
  EXPECT_EQ(op.update(f, Eigen::Vector3d::Zero(), 1e-3, true), f);
  EXPECT_EQ(op.limitedTicks(), 1u);
}

TEST(TwoPortOperatorSide, TheDamperEngagesInProportionToTheBudgetsShortfall) {
  TwoPortSettings s;
  s.reserve_j = 0.01;
  s.damping_level_j = 0.04;      // budget 0.01 of 0.04: three quarters of the damper
  s.damping_ns_per_m = 20.0;     // at the handle
  s.arm_damping_ns_per_m = 0.0;  // no margin: the budget stays the reserve
  const double robot_per_hand = 1.0 / (3.0 * 0.15);  // the shipped scales
  OperatorPortPassivity op = pairedOperator(s, robot_per_hand);
  const Eigen::Vector3d f(-20.0, 0.0, 0.0);
  const Eigen::Vector3d dx(2e-4, 0.0, 0.0);  // pressing into the force at 0.2 m/s: no release
  const Eigen::Vector3d out = op.update(f, dx, 1e-3, true);
  const double alpha = 0.75 * 20.0 * robot_per_hand;
  EXPECT_NEAR(out.x(), -20.0 - alpha * 0.2, 1e-9);
  // With a budget above the level the damper is off.
  TwoPortSettings rich = s;
  rich.reserve_j = 0.05;
  OperatorPortPassivity op2 = pairedOperator(rich, robot_per_hand);
  EXPECT_EQ(op2.update(f, dx, 1e-3, true), f);
}

/// The margin the operator port credits for a hand moving sinusoidally on x at frequency_hz,
/// and the hand's b v^2 integral it is compared with (seconds of motion, 1 kHz).
std::pair<double, double> armMarginOf(double frequency_hz, bool hand_on) {
  TwoPortSettings s;
  s.arm_damping_ns_per_m = 3.0;
  s.voluntary_band_hz = 2.0;
  s.margin_cap_j = 1e9;
  s.damping_ns_per_m = 0.0;
  OperatorPortPassivity op = pairedOperator(s, 1.0);
  const double dt = 1e-3, amplitude = 0.01, w = 2.0 * std::numbers::pi * frequency_hz;
  double x_prev = 0.0, bv2 = 0.0;
  for (int n = 1; n <= 5000; ++n) {
    const double x = amplitude * std::sin(w * n * dt);
    const double v = (x - x_prev) / dt;
    op.update(Eigen::Vector3d::Zero(), Eigen::Vector3d(x - x_prev, 0, 0), dt, hand_on);
    if (n > 1000) bv2 += 3.0 * v * v * dt;
    x_prev = x;
  }
  // The first second is the filter's start-up: the comparison takes the last four.
  return {op.energy().margin()(0), bv2};
}

TEST(TwoPortOperatorSide, TheArmsMarginIsItsDampingOnMotionItDoesNotIntend) {
  // Above the voluntary band (2 Hz) the credit is nearly b v^2 (first-order high-pass gain
  // f / sqrt(f^2 + 2^2)); well inside it, little of it.
  const auto [fast, fast_bv2] = armMarginOf(10.0, true);
  const double fast_gain = 100.0 / (100.0 + 4.0);
  EXPECT_GT(fast, 0.95 * fast_gain * fast_bv2);
  EXPECT_LT(fast, 1.3 * fast_gain * fast_bv2);  // + the start-up second
  const auto [slow, slow_bv2] = armMarginOf(0.5, true);
  EXPECT_LT(slow, 0.1 * slow_bv2);
  EXPECT_GT(slow, 0.0);
  // No hand on the handle: nothing.
  EXPECT_EQ(armMarginOf(10.0, false).first, 0.0);
}

TEST(TwoPortOperatorSide, TheMarginIsHeldToItsCapAndNeverAdvertised) {
  PortEnergy e(0.05, 0.1);
  const Eigen::Array3d none = Eigen::Array3d::Zero();
  e.addMargin(Eigen::Array3d(0.02, 0.2, 0.0), none);
  // x: 0.05 reserve + 0.02 below the 0.1 cap; y: only 0.05 of the 0.2 fits.
  EXPECT_NEAR(e.margin()(0), 0.02, 1e-12);
  EXPECT_NEAR(e.margin()(1), 0.05, 1e-12);
  EXPECT_NEAR(e.available(none)(1), 0.1, 1e-12);
  EXPECT_EQ(e.advertised()(0), 0.0);
  EXPECT_EQ(e.in()(0), 0.0);
  // Input energy on top of a full level is advertised, as before.
  e.add(Eigen::Array3d(0.3, 0.0, 0.0), none);
  EXPECT_NEAR(e.advertised()(0), 0.3, 1e-12);
  e.reset();
  EXPECT_EQ(e.margin()(1), 0.0);
}

}  // namespace
}  // namespace tether
