// Peers of another wire version next to the current code, in one process on DDS domains 206 and
// 207: an operator station and a robot server of wire version 1 (the current types registered
// under the version-1 topic names: what matters is the name), and one of a newer version. Each is
// refused once, by participant and topic; a current peer never is.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "protocol/dds.hpp"
#include "protocol/wire_version.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr const char* kRobot = "wv";
constexpr double kTimeoutS = 5.0;

template <typename T>
std::unique_ptr<Topic<T>> oldTopic(const Participant& participant, const std::string& name) {
  return std::make_unique<Topic<T>>(participant, name, defaultQos(StreamTraits<T>::kStream));
}

TEST(WireVersionWatch, AnOldOperatorIsRefusedOnceByParticipantAndTopicACurrentOneNever) {
  constexpr int kDomain = 206;
  test::LogCapture log;
  Participant robot(kDomain);
  WireVersionWatch watch(robot, kRobot, "robot_server");
  // A current operator first: had it been refused, it would be so before the old one.
  Participant current(kDomain);
  Topic<tether_TeleopTarget> current_targets(current, kRobot);
  Writer<tether_TeleopTarget> current_writer(current, current_targets);
  Topic<tether_WrenchFeedback> current_wrenches(current, kRobot);
  Reader<tether_WrenchFeedback> current_reader(current, current_wrenches);
  Participant old_station(kDomain);
  auto old_targets = oldTopic<tether_TeleopTarget>(old_station, "tether/wv/target");
  auto old_writer = std::make_unique<Writer<tether_TeleopTarget>>(old_station, *old_targets);
  tether_TeleopTarget t{};
  t.seq = 1;
  EXPECT_TRUE(old_writer->write(t));

  ASSERT_TRUE(test::waitFor([&] { return watch.count() >= 1; }, kTimeoutS));
  EXPECT_EQ(watch.count(), 1u);
  const std::vector<WireVersionRefusal> refusals = watch.refusals();
  ASSERT_EQ(refusals.size(), 1u);
  const WireVersionRefusal& r = refusals[0];
  const Guid station = participantGuid(old_station);
  EXPECT_EQ(r.participant, station);
  EXPECT_NE(r.participant, participantGuid(current));
  EXPECT_EQ(r.topic, "tether/wv/target");
  EXPECT_EQ(r.stream, Stream::kTarget);
  EXPECT_EQ(r.version, 1u);
  EXPECT_TRUE(r.writes);
  EXPECT_EQ(r.peer, WirePeer::kOperatorStation);
  EXPECT_EQ(r.description,
            "refused an operator station speaking Tether wire version 1 (participant " +
                station.str() +
                ", writes tether/wv/target without the passivity energy fields, the rotational "
                "passivity energy fields and the base command): "
                "upgrade it to wire version " +
                std::to_string(kWireVersion));
  EXPECT_EQ(watch.present(WirePeer::kOperatorStation), 1u);
  EXPECT_EQ(watch.present(WirePeer::kRobotServer), 0u);
  WireVersionRefusal newest;
  ASSERT_TRUE(watch.newest(WirePeer::kOperatorStation, newest));
  EXPECT_EQ(newest.description, r.description);
  EXPECT_FALSE(watch.newest(WirePeer::kRobotServer, newest));

  // It leaves, and comes back: present again, not said again (same participant, same topic).
  old_writer.reset();
  ASSERT_TRUE(
      test::waitFor([&] { return watch.present(WirePeer::kOperatorStation) == 0; }, kTimeoutS));
  old_writer = std::make_unique<Writer<tether_TeleopTarget>>(old_station, *old_targets);
  ASSERT_TRUE(
      test::waitFor([&] { return watch.present(WirePeer::kOperatorStation) == 1; }, kTimeoutS));
  EXPECT_EQ(watch.count(), 1u);
  const std::vector<std::string> said =
      log.linesWith("robot_server: refused an operator station", spdlog::level::err);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0], "robot_server: " + r.description);
  EXPECT_TRUE(log.linesWith("refused", spdlog::level::info).empty());
}

TEST(WireVersionWatch, AnOldRobotAndANewerOneAreRefusedOnTheStationsSide) {
  constexpr int kDomain = 207;
  Participant station(kDomain);
  WireVersionWatch watch(station, kRobot, "operator_station");
  // Not refused: a current robot, and an old robot of another name.
  Participant current(kDomain);
  Topic<tether_WrenchFeedback> current_wrenches(current, kRobot);
  Writer<tether_WrenchFeedback> current_writer(current, current_wrenches);
  Participant other_robot(kDomain);
  auto other_wrenches = oldTopic<tether_WrenchFeedback>(other_robot, "tether/other/wrench");
  Writer<tether_WrenchFeedback> other_writer(other_robot, *other_wrenches);
  // Refused: a robot of wire version 1 writing wrenches, one of version 5 reading targets.
  Participant old_robot(kDomain);
  auto old_wrenches = oldTopic<tether_WrenchFeedback>(old_robot, "tether/wv/wrench");
  Writer<tether_WrenchFeedback> old_writer(old_robot, *old_wrenches);
  Participant newer_robot(kDomain);
  auto newer_targets = oldTopic<tether_TeleopTarget>(newer_robot, "tether/wv/target_v5");
  auto newer_reader = std::make_unique<Reader<tether_TeleopTarget>>(newer_robot, *newer_targets);

  ASSERT_TRUE(test::waitFor([&] { return watch.count() >= 2; }, kTimeoutS));
  EXPECT_EQ(watch.count(), 2u);
  EXPECT_EQ(watch.present(WirePeer::kRobotServer), 2u);
  EXPECT_EQ(watch.present(WirePeer::kOperatorStation), 0u);
  const std::vector<WireVersionRefusal> refusals = watch.refusals();
  ASSERT_EQ(refusals.size(), 2u);
  const auto find = [&](const Guid& participant) -> const WireVersionRefusal* {
    for (const WireVersionRefusal& r : refusals) {
      if (r.participant == participant) return &r;
    }
    return nullptr;
  };
  const WireVersionRefusal* old = find(participantGuid(old_robot));
  ASSERT_NE(old, nullptr);
  EXPECT_EQ(old->topic, "tether/wv/wrench");
  EXPECT_EQ(old->version, 1u);
  EXPECT_TRUE(old->writes);
  EXPECT_EQ(old->peer, WirePeer::kRobotServer);
  EXPECT_NE(old->description.find("refused a robot_server speaking Tether wire version 1"),
            std::string::npos)
      << old->description;
  const WireVersionRefusal* newer = find(participantGuid(newer_robot));
  ASSERT_NE(newer, nullptr);
  EXPECT_EQ(newer->topic, "tether/wv/target_v5");
  EXPECT_EQ(newer->version, 5u);
  EXPECT_FALSE(newer->writes);
  EXPECT_EQ(newer->peer, WirePeer::kRobotServer);
  EXPECT_NE(newer->description.find("reads tether/wv/target_v5"), std::string::npos);
  EXPECT_NE(newer->description.find("upgrade this side to wire version 5"), std::string::npos);

  newer_reader.reset();
  ASSERT_TRUE(test::waitFor([&] { return watch.present(WirePeer::kRobotServer) == 1; }, kTimeoutS));
  WireVersionRefusal newest;
  ASSERT_TRUE(watch.newest(WirePeer::kRobotServer, newest));
  EXPECT_EQ(watch.count(), 2u);
}

}  // namespace
}  // namespace tether
