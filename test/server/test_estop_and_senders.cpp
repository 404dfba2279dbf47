// Who may release an e-stop (EstopBoard: only the participant that engaged it, or the robot's
// console), and per-holder sequence tracking (TargetInbox: a new holder's numbering is its own).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "robot_server/server/estop_board.hpp"
#include "robot_server/server/target_inbox.hpp"

namespace tether {
namespace {

Guid participant(std::uint8_t identity, std::uint8_t instance) {
  Guid g;
  for (int i = 0; i < 6; ++i) g.v[i] = static_cast<std::uint8_t>(identity + i);  // the identity
  for (int i = 6; i < 12; ++i) g.v[i] = static_cast<std::uint8_t>(instance + i);
  g.v[15] = 0xc1;
  return g;
}

TEST(EstopBoard, OnlyTheParticipantThatEngagedAStopReleasesIt) {
  EstopBoard board(/*by_identity=*/false);
  const Guid officer = participant(1, 1), other = participant(2, 1);
  EXPECT_FALSE(board.engaged());
  EXPECT_EQ(board.fromPeer(officer, "safety_officer", true, 10), EstopOutcome::kEngaged);
  EXPECT_EQ(board.fromPeer(officer, "safety_officer", true, 11), EstopOutcome::kAlreadyEngaged);
  // Another participant releasing under the officer's name: refused, the robot stays stopped.
  EXPECT_EQ(board.fromPeer(other, "safety_officer", false, 12), EstopOutcome::kRefused);
  EXPECT_TRUE(board.engaged());
  EXPECT_EQ(board.refusedReleases(), 1u);
  // A release of something nobody engaged changes nothing.
  EXPECT_EQ(board.fromPeer(other, "op_a", false, 13), EstopOutcome::kNotEngaged);
  // Two stops under one name by two participants: each releases its own only.
  EXPECT_EQ(board.fromPeer(other, "safety_officer", true, 14), EstopOutcome::kEngaged);
  EXPECT_EQ(board.fromPeer(officer, "safety_officer", false, 15), EstopOutcome::kReleased);
  EXPECT_TRUE(board.engaged());
  EXPECT_EQ(board.describe(), fmt::format("'safety_officer' (participant {})", other.str()));
  EXPECT_EQ(board.fromPeer(other, "safety_officer", false, 16), EstopOutcome::kReleased);
  EXPECT_FALSE(board.engaged());
  EXPECT_EQ(board.describe(), "none");
  // Plain mode: the same tool restarted is another participant (same identity bytes, other
  // instance) and cannot release; the console can.
  board.fromPeer(officer, "safety_officer", true, 17);
  EXPECT_EQ(board.fromPeer(participant(1, 9), "safety_officer", false, 18), EstopOutcome::kRefused);
  EXPECT_EQ(board.releaseFromConsole("safety_officer"), 1);
  EXPECT_FALSE(board.engaged());
}

TEST(EstopBoard, SecureModeComparesTheCertificateBoundIdentity) {
  EstopBoard board(/*by_identity=*/true);
  const Guid officer = participant(1, 1);
  board.fromPeer(officer, "safety_officer", true, 1);
  // The restarted officer tool (same certificate: same first 6 bytes, new instance) releases.
  EXPECT_EQ(board.fromPeer(participant(2, 1), "safety_officer", false, 2), EstopOutcome::kRefused);
  EXPECT_EQ(board.fromPeer(participant(1, 7), "safety_officer", false, 3), EstopOutcome::kReleased);
  EXPECT_FALSE(board.engaged());
}

TEST(EstopBoard, TheConsoleOverridesAndAFullTableStaysStopped) {
  EstopBoard board(false, /*capacity=*/3);
  for (std::uint8_t i = 0; i < 3; ++i) {
    EXPECT_EQ(board.fromPeer(participant(i, 0), fmt::format("s{}", i), true, i),
              EstopOutcome::kEngaged);
  }
  EXPECT_EQ(board.fromPeer(participant(9, 0), "late", true, 5), EstopOutcome::kOverflow);
  // Every tracked owner releases: the stop beyond the table still holds the robot.
  for (std::uint8_t i = 0; i < 3; ++i) {
    EXPECT_EQ(board.fromPeer(participant(i, 0), fmt::format("s{}", i), false, 6),
              EstopOutcome::kReleased);
  }
  EXPECT_TRUE(board.engaged());
  board.engageFromConsole(7);
  EXPECT_EQ(board.describe(), "console, and more");
  EXPECT_EQ(board.releaseFromConsole("nobody"), 0);
  EXPECT_EQ(board.releaseFromConsole("all"), 2);  // the console's and the untracked one
  EXPECT_FALSE(board.engaged());
}

tether_TeleopTarget target(std::uint64_t seq, TimeNs stamp) {
  tether_TeleopTarget t{};
  t.seq = seq;
  t.stamp_ns = stamp;
  t.frame = tether_FRAME_WORLD;
  t.clutch_engaged = true;
  t.x_d[0] = 0.5;
  t.x_d[2] = 0.8;
  return t;
}

TEST(TargetInbox, ANewHolderNumbersItsTargetsOnItsOwn) {
  // A regression: one sequence tracker was shared by every holder, so a new holder counting from 1
  // after the previous one's 1000 was rejected as a duplicate.
  constexpr TimeNs kMs = 1'000'000;
  TargetInbox shared("tether/t/target_v4");
  TargetInbox per_holder("tether/t/target_v4");
  TimeNs now = kNsPerSecond;
  for (std::uint64_t seq = 1; seq <= 1000; ++seq, now += kMs) {
    ASSERT_TRUE(shared.receive(target(seq, now), now));
    ASSERT_TRUE(per_holder.receive(target(seq, now), now));
  }
  per_holder.newSender();  // the authority's holder epoch moved
  int shared_accepted = 0, per_holder_accepted = 0;
  for (std::uint64_t seq = 1; seq <= 100; ++seq, now += kMs) {
    shared_accepted += shared.receive(target(seq, now), now);
    per_holder_accepted += per_holder.receive(target(seq, now), now);
  }
  EXPECT_EQ(per_holder_accepted, 100);
  EXPECT_EQ(per_holder.rejects().total(), 0u);
  EXPECT_EQ(shared_accepted, 0);  // what the shared tracker did: every one a "duplicate"
  EXPECT_EQ(shared.rejects()[RejectReason::kDuplicate], 100u);
}

}  // namespace
}  // namespace tether
