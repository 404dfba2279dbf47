// The DDS network settings (--interface, --peer, network:): the Cyclone XML made for each rule,
// the validation of interfaces and peers, the command line over the YAML keys.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config.hpp"
#include "protocol/dds_config.hpp"
#include "test/protocol/pki_util.hpp"
#include "test/util/text_match.hpp"

namespace tether {
namespace {

/// Every match of the first group of pattern (POSIX extended syntax) in text, in order.
std::vector<std::string> all(const std::string& text, const std::string& pattern) {
  return test::firstGroups(text, pattern);
}

std::vector<std::string> peersOf(const std::string& xml) {
  return all(xml, "<Peer address=\"([^\"]*)\"/>");
}
std::vector<std::string> interfacesOf(const std::string& xml) {
  return all(xml, "<NetworkInterface name=\"([^\"]*)\"/>");
}
std::vector<std::string> allowMulticastOf(const std::string& xml) {
  return all(xml, "<AllowMulticast>([^<]*)</AllowMulticast>");
}
std::vector<std::string> participantIndexOf(const std::string& xml) {
  return all(xml, "<ParticipantIndex>([^<]*)</ParticipantIndex>");
}

using Strings = std::vector<std::string>;

TEST(DdsNetwork, DefaultsAreTheLoopbackFile) {
  const DdsNetwork defaults;
  EXPECT_EQ(defaults.interface, "lo");
  EXPECT_EQ(defaults.peers, Strings{"localhost"});
  EXPECT_EQ(ddsDiscovery(defaults), DdsDiscovery::kLoopback);
  // The XML for the defaults says what deploy/cyclonedds.xml says.
  const std::string file = test::readFile(defaultDdsConfigPath());
  const std::string xml = ddsConfigXml(defaults);
  EXPECT_EQ(interfacesOf(xml), interfacesOf(file));
  EXPECT_EQ(peersOf(xml), peersOf(file));
  EXPECT_EQ(allowMulticastOf(xml), allowMulticastOf(file));
  EXPECT_EQ(participantIndexOf(xml), participantIndexOf(file));
  EXPECT_EQ(all(xml, "<MaxAutoParticipantIndex>([^<]*)<"),
            all(file, "<MaxAutoParticipantIndex>([^<]*)<"));
}

TEST(DdsNetwork, PeersGiveUnicastDiscoveryWithLocalhostFirst) {
  const DdsNetwork network{"veth0", {"10.77.0.2", "robot.local", "localhost", "10.77.0.2"}};
  EXPECT_EQ(ddsDiscovery(network), DdsDiscovery::kUnicast);
  const std::string xml = ddsConfigXml(network);
  EXPECT_EQ(xml.rfind("<CycloneDDS", 0), 0u) << "Cyclone reads a value starting with '<' as XML";
  EXPECT_EQ(interfacesOf(xml), Strings{"veth0"});
  EXPECT_EQ(peersOf(xml), (Strings{"localhost", "10.77.0.2", "robot.local"}));
  EXPECT_EQ(allowMulticastOf(xml), Strings{"false"});
  EXPECT_EQ(participantIndexOf(xml), Strings{"auto"});
  EXPECT_EQ(xml.find("udp6"), std::string::npos);
}

TEST(DdsNetwork, AnInterfaceAloneGivesMulticastDiscovery) {
  const DdsNetwork network{"eth1", {"localhost"}};
  EXPECT_EQ(ddsDiscovery(network), DdsDiscovery::kMulticast);
  const std::string xml = ddsConfigXml(network);
  EXPECT_EQ(interfacesOf(xml), Strings{"eth1"});
  EXPECT_TRUE(allowMulticastOf(xml).empty()) << "Cyclone's default: multicast where it works";
  EXPECT_TRUE(peersOf(xml).empty());
  EXPECT_EQ(participantIndexOf(xml), Strings{"auto"}) << "fixed ports for a firewall";
}

TEST(DdsNetwork, AutoLetsCycloneChooseAndIpv6SelectsUdp6) {
  const std::string xml = ddsConfigXml(DdsNetwork{"auto", {"fd00::2"}});
  EXPECT_TRUE(interfacesOf(xml).empty());
  EXPECT_NE(xml.find("<NetworkInterface autodetermine=\"true\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<Transport>udp6</Transport>"), std::string::npos);
  EXPECT_EQ(peersOf(xml), (Strings{"::1", "fd00::2"}));
}

TEST(DdsNetwork, RequestsFollowTheRules) {
  EXPECT_FALSE(DdsNetworkRequest{}.network().has_value()) << "neither: the loopback file";
  const DdsNetwork peers_only = *DdsNetworkRequest{"", {"10.0.0.2"}}.network();
  EXPECT_EQ(peers_only.interface, "auto");
  EXPECT_EQ(ddsDiscovery(peers_only), DdsDiscovery::kUnicast);
  const DdsNetwork interface_only = *DdsNetworkRequest{"eth0", {}}.network();
  EXPECT_EQ(interface_only.peers, Strings{"localhost"});
  EXPECT_EQ(ddsDiscovery(interface_only), DdsDiscovery::kMulticast);
  // The command line over the YAML, key by key.
  const DdsNetworkRequest yaml{"eth0", {"10.0.0.2"}};
  const DdsNetworkRequest merged = DdsNetworkRequest{"", {"10.0.0.3"}}.over(yaml);
  EXPECT_EQ(merged.interface, "eth0");
  EXPECT_EQ(merged.peers, Strings{"10.0.0.3"});
}

std::string validationError(const DdsNetwork& network) {
  try {
    validateDdsNetwork(network);
  } catch (const DdsNetworkError& e) {
    return e.what();
  }
  return "";
}

TEST(DdsNetwork, AMissingInterfaceIsNamedWithTheOnesThatExist) {
  const std::string error = validationError(DdsNetwork{"tether_nope0", {"localhost"}});
  EXPECT_NE(error.find("'tether_nope0'"), std::string::npos) << error;
  EXPECT_NE(error.find("no such network interface"), std::string::npos) << error;
  EXPECT_NE(error.find("lo"), std::string::npos) << "lists the interfaces there are: " << error;
  EXPECT_EQ(validationError(DdsNetwork{"lo", {"127.0.0.1"}}), "");
  EXPECT_EQ(validationError(DdsNetwork{"auto", {"robot-1.lab.example"}}), "");
}

TEST(DdsNetwork, PeersThatAreNoHostAreNamed) {
  for (const std::string bad : {"a<b", "host name", "-robot", "robot-", "a..b", "10.0.0.1\"/>",
                                "${HOME}", "robot:7400", ""}) {
    const std::string error = validationError(DdsNetwork{"lo", {"localhost", bad}});
    EXPECT_NE(error.find("--peer '" + bad + "'"), std::string::npos) << bad << ": " << error;
  }
  EXPECT_NE(validationError(DdsNetwork{"lo", {"10.0.0.1", "fd00::1"}}).find("mixed"),
            std::string::npos);
  EXPECT_NE(validationError(DdsNetwork{"lo\"/>", {"10.0.0.1"}}).find("not an interface name"),
            std::string::npos);
}

TEST(DdsNetwork, YamlKeysAreReadAndChecked) {
  {
    const ConfigFile file = ConfigFile::fromString(
        "network:\n  interface: eth0\n  peers: [10.0.0.2, robot.local]\n", "op.yaml");
    const DdsNetworkRequest r = readDdsNetwork(file.root().childOr("network"));
    EXPECT_EQ(r.interface, "eth0");
    EXPECT_EQ(r.peers, (Strings{"10.0.0.2", "robot.local"}));
    EXPECT_NO_THROW(file.finish());
  }
  {
    const ConfigFile file = ConfigFile::fromString("network:\n  peers: [ok, 'b d']\n", "op.yaml");
    try {
      readDdsNetwork(file.root().childOr("network"));
      FAIL() << "a bad peer must be an error";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("op.yaml"), std::string::npos) << what;
      EXPECT_NE(what.find("network.peers"), std::string::npos) << what;
      EXPECT_NE(what.find("'b d'"), std::string::npos) << what;
    }
  }
  {
    const ConfigFile file = ConfigFile::fromString("network:\n  peer: [x]\n", "op.yaml");
    readDdsNetwork(file.root().childOr("network"));
    EXPECT_THROW(file.finish(), ConfigError) << "network.peer is a typo of network.peers";
  }
}

}  // namespace
}  // namespace tether
