// The robot server's link next to an operator station of wire version 2 on DDS domain 209, and of
// version 3 on 184 (in this process: the current types registered under the old topic names; what
// matters is the name): refused once per topic with one error line naming it; a current station
// is not.
#include <gtest/gtest.h>

#include <string>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "robot_server/server/dds_server_link.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr const char* kRobot = "wvsrv";

/// The server's link next to a current station and one of `version` (its target and wrench topics
/// under that version's names) on `domain`: the old one refused once per topic, naming what its
/// types lack; the current one never.
void expectOldStationRefused(int domain, int version, const std::string& lacks) {
  test::LogCapture log;
  SteadyClock clock;
  ServerLinkOptions options;
  options.domain = domain;
  options.robot = kRobot;
  DdsServerLink link(clock, options);
  Participant current(domain);
  Topic<tether_TeleopTarget> current_targets(current, kRobot);
  Writer<tether_TeleopTarget> current_writer(current, current_targets);
  Participant old_station(domain);
  const std::string suffix = "_v" + std::to_string(version);
  const std::string target_topic = "tether/wvsrv/target" + suffix;
  const std::string wrench_topic = "tether/wvsrv/wrench" + suffix;
  Topic<tether_TeleopTarget> old_targets(old_station, target_topic, defaultQos(Stream::kTarget));
  Writer<tether_TeleopTarget> old_writer(old_station, old_targets);
  Topic<tether_WrenchFeedback> old_wrenches(old_station, wrench_topic, defaultQos(Stream::kWrench));
  Reader<tether_WrenchFeedback> old_reader(old_station, old_wrenches);

  const WireVersionWatch& watch = link.wireVersionWatch();
  ASSERT_TRUE(test::waitFor([&] { return watch.count() >= 2; }, 5.0));
  tether_TeleopTarget t{};
  for (std::uint64_t seq = 1; seq <= 20; ++seq) {
    t.seq = seq;
    old_writer.write(t);
  }
  link.pollStatus();
  EXPECT_EQ(watch.count(), 2u);
  EXPECT_EQ(watch.present(WirePeer::kOperatorStation), 2u);
  EXPECT_EQ(link.targetsFromOthers(), 0u);  // nothing of it reached the authority either
  const std::string guid = participantGuid(old_station).str();
  const std::vector<std::string> target = log.linesWith(target_topic, spdlog::level::err);
  ASSERT_EQ(target.size(), 1u);
  EXPECT_EQ(target[0], "robot_server: refused an operator station speaking Tether wire version " +
                           std::to_string(version) + " (participant " + guid + ", writes " +
                           target_topic + " without " + lacks + "): upgrade it to wire version 4");
  const std::vector<std::string> wrench = log.linesWith(wrench_topic, spdlog::level::err);
  ASSERT_EQ(wrench.size(), 1u);
  EXPECT_NE(
      wrench[0].find("(participant " + guid + ", reads " + wrench_topic + " without " + lacks),
      std::string::npos)
      << wrench[0];
  EXPECT_EQ(log.linesWith(participantGuid(current).str(), spdlog::level::err).size(), 0u);
}

TEST(DdsServerLinkWireVersion, AVersion2StationIsRefusedOnceNamingItsTopics) {
  expectOldStationRefused(209, 2, "the rotational passivity energy fields and the base command");
}

TEST(DdsServerLinkWireVersion, AVersion3StationWithoutTheBaseCommandIsRefusedOnceLikewise) {
  expectOldStationRefused(184, 3, "the base command");
}

}  // namespace
}  // namespace tether
