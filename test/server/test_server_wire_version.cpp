// The robot server's link next to an operator station of wire version 2 on DDS domain 209 (in
// this process: the current types registered under the version-2 topic names; what matters is
// the name): refused once per topic with one error line naming it; a current station is not.
#include <gtest/gtest.h>

#include <string>

#include "common/clock.hpp"
#include "protocol/dds.hpp"
#include "robot_server/server/dds_server_link.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

constexpr int kDomain = 209;
constexpr const char* kRobot = "wvsrv";

TEST(DdsServerLinkWireVersion, AnOldOperatorStationIsRefusedOnceNamingItsTopics) {
  test::LogCapture log;
  SteadyClock clock;
  ServerLinkOptions options;
  options.domain = kDomain;
  options.robot = kRobot;
  DdsServerLink link(clock, options);
  // A current station first, then one of wire version 2 (no rotational energy): targets out,
  // wrenches in.
  Participant current(kDomain);
  Topic<tether_TeleopTarget> current_targets(current, kRobot);
  Writer<tether_TeleopTarget> current_writer(current, current_targets);
  Participant old_station(kDomain);
  Topic<tether_TeleopTarget> old_targets(old_station, "tether/wvsrv/target_v2",
                                         defaultQos(Stream::kTarget));
  Writer<tether_TeleopTarget> old_writer(old_station, old_targets);
  Topic<tether_WrenchFeedback> old_wrenches(old_station, "tether/wvsrv/wrench_v2",
                                            defaultQos(Stream::kWrench));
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
  const std::vector<std::string> target =
      log.linesWith("tether/wvsrv/target_v2", spdlog::level::err);
  ASSERT_EQ(target.size(), 1u);
  EXPECT_EQ(
      target[0],
      "robot_server: refused an operator station speaking Tether wire version 2 (participant " +
          guid +
          ", writes tether/wvsrv/target_v2 without the rotational passivity energy fields): "
          "upgrade it to wire version 3");
  const std::vector<std::string> wrench =
      log.linesWith("tether/wvsrv/wrench_v2", spdlog::level::err);
  ASSERT_EQ(wrench.size(), 1u);
  EXPECT_NE(wrench[0].find("(participant " + guid + ", reads tether/wvsrv/wrench_v2 without"),
            std::string::npos)
      << wrench[0];
  EXPECT_EQ(log.linesWith(participantGuid(current).str(), spdlog::level::err).size(), 0u);
}

}  // namespace
}  // namespace tether
