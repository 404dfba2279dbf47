// The topic names: the wire version in the names of the streams whose types it changed, and the
// way back from a name to its stream and version; the refusal a foreign-version name gets.
#include <gtest/gtest.h>

#include <string>

#include "protocol/streams.hpp"
#include "protocol/wire_version.hpp"

namespace tether {
namespace {

TEST(Streams, TargetAndWrenchCarryTheWireVersionTheOthersDoNot) {
  static_assert(kWireVersion == 4, "wire version 4 named below: update the literals");
  EXPECT_EQ(topicName("sim", Stream::kTarget), "tether/sim/target_v4");
  EXPECT_EQ(topicName("sim", Stream::kWrench), "tether/sim/wrench_v4");
  EXPECT_EQ(std::string(streamName(Stream::kTarget)),
            "target_v" + std::to_string(tether_WIRE_VERSION));
  EXPECT_EQ(topicName("sim", Stream::kStatus), "tether/sim/status");
  EXPECT_EQ(topicName("sim", Stream::kControlRequest), "tether/sim/control_request");
  EXPECT_EQ(topicName("arm_2", Stream::kEstop), "tether/arm_2/estop");
  EXPECT_STREQ(streamBaseName(Stream::kTarget), "target");
  EXPECT_TRUE(streamCarriesWireVersion(Stream::kWrench));
  EXPECT_FALSE(streamCarriesWireVersion(Stream::kState));
  EXPECT_THROW(topicName("a/b", Stream::kTarget), std::invalid_argument);
}

TEST(Streams, ATopicNameGivesItsStreamAndWireVersion) {
  for (Stream stream : {Stream::kTarget, Stream::kWrench}) {
    const std::optional<TopicWireVersion> own = topicWireVersion("sim", topicName("sim", stream));
    ASSERT_TRUE(own.has_value());
    EXPECT_EQ(own->stream, stream);
    EXPECT_EQ(own->version, kWireVersion);
  }
  const std::optional<TopicWireVersion> v1 = topicWireVersion("sim", "tether/sim/target");
  ASSERT_TRUE(v1.has_value());
  EXPECT_EQ(v1->stream, Stream::kTarget);
  EXPECT_EQ(v1->version, 1u);
  const std::optional<TopicWireVersion> v13 = topicWireVersion("sim", "tether/sim/wrench_v13");
  ASSERT_TRUE(v13.has_value());
  EXPECT_EQ(v13->stream, Stream::kWrench);
  EXPECT_EQ(v13->version, 13u);
  for (const char* other :
       {"tether/sim/status", "tether/sim/targets", "tether/sim/target_v", "tether/sim/target_v0",
        "tether/sim/target_v02", "tether/sim/target_v2x", "tether/sim/target_vx",
        "tether/other/target", "tether/simx/wrench", "tether/si/wrench", "tether/sim", "sim/target",
        "", "tether/sim/target_v12345678901"}) {
    EXPECT_FALSE(topicWireVersion("sim", other).has_value()) << other;
  }
}

TEST(WireVersionRefusal, OnlyAnotherVersionOfThisRobotsTopicsIsRefusedNamingThePeer) {
  Guid g;
  g.v[0] = 0xab;
  g.v[15] = 0x01;
  EXPECT_FALSE(wireVersionRefusal("sim", "tether/sim/target_v4", g, true).has_value());
  EXPECT_FALSE(wireVersionRefusal("sim", "tether/sim/status", g, true).has_value());
  EXPECT_FALSE(wireVersionRefusal("sim", "tether/arm/target", g, true).has_value());

  const std::optional<WireVersionRefusal> old_station =
      wireVersionRefusal("sim", "tether/sim/target", g, true);
  ASSERT_TRUE(old_station.has_value());
  EXPECT_EQ(old_station->peer, WirePeer::kOperatorStation);
  EXPECT_EQ(old_station->version, 1u);
  EXPECT_EQ(old_station->description,
            "refused an operator station speaking Tether wire version 1 (participant " + g.str() +
                ", writes tether/sim/target without the passivity energy fields, the rotational "
                "passivity energy fields and the base command): upgrade it to wire version 4");
  // A station of version 2 (translational energy only) lacks the rotational axes and the base
  // command; one of version 3 the base command alone.
  const std::optional<WireVersionRefusal> v2_station =
      wireVersionRefusal("sim", "tether/sim/target_v2", g, true);
  ASSERT_TRUE(v2_station.has_value());
  EXPECT_EQ(v2_station->version, 2u);
  EXPECT_EQ(v2_station->description,
            "refused an operator station speaking Tether wire version 2 (participant " + g.str() +
                ", writes tether/sim/target_v2 without the rotational passivity energy fields and "
                "the base command): upgrade it to wire version 4");
  const std::optional<WireVersionRefusal> v3_station =
      wireVersionRefusal("sim", "tether/sim/target_v3", g, true);
  ASSERT_TRUE(v3_station.has_value());
  EXPECT_EQ(v3_station->version, 3u);
  EXPECT_EQ(v3_station->description,
            "refused an operator station speaking Tether wire version 3 (participant " + g.str() +
                ", writes tether/sim/target_v3 without the base command): upgrade it to wire "
                "version 4");
  // Who reads targets or writes wrenches is a robot server; who reads wrenches a station.
  EXPECT_EQ(wireVersionRefusal("sim", "tether/sim/target", g, false)->peer, WirePeer::kRobotServer);
  EXPECT_EQ(wireVersionRefusal("sim", "tether/sim/wrench", g, true)->peer, WirePeer::kRobotServer);
  EXPECT_EQ(wireVersionRefusal("sim", "tether/sim/wrench", g, false)->peer,
            WirePeer::kOperatorStation);
  // A newer peer: this side is the one to upgrade.
  const std::optional<WireVersionRefusal> newer =
      wireVersionRefusal("sim", "tether/sim/wrench_v5", g, true);
  ASSERT_TRUE(newer.has_value());
  EXPECT_EQ(newer->version, 5u);
  EXPECT_EQ(newer->description,
            "refused a robot_server speaking Tether wire version 5 (participant " + g.str() +
                ", writes tether/sim/wrench_v5, a layout this build (wire version 4) does not "
                "know): upgrade this side to wire version 5");
}

}  // namespace
}  // namespace tether
