#include "protocol/dds_config.hpp"

#include <arpa/inet.h>
#include <net/if.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string_view>

#include <dds/ddsrt/log.h>
#include <spdlog/spdlog.h>

#include "common/clock.hpp"
#include "common/config.hpp"
#include "common/rate_loop.hpp"
#include "tether_source_paths.hpp"

namespace tether {
namespace {

constexpr const char* kSourceConfig = TETHER_SOURCE_DIR "/deploy/cyclonedds.xml";
constexpr const char* kInstalledConfig = TETHER_INSTALL_DATA_DIR "/cyclonedds.xml";
constexpr const char* kLocalhost = "localhost";

bool isIpv4Literal(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

bool isIpv6Literal(const std::string& s) {
  in6_addr a{};
  return inet_pton(AF_INET6, s.c_str(), &a) == 1;
}

/// RFC 1123: dot-separated labels of letters, digits and '-', 1 to 63 characters, not starting
/// or ending with '-'; 253 characters at most.
bool isHostname(const std::string& s) {
  if (s.empty() || s.size() > 253) return false;
  std::size_t label = 0;
  char previous = '.';
  for (const char c : s) {
    if (c == '.') {
      if (label == 0 || previous == '-') return false;
      label = 0;
    } else {
      const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
      if (!alnum && c != '-') return false;
      if (c == '-' && label == 0) return false;
      if (++label > 63) return false;
    }
    previous = c;
  }
  return previous != '-' && previous != '.';
}

/// What is wrong with a peer's spelling; "" when it is a hostname or an IP literal.
std::string peerProblem(const std::string& peer) {
  if (isIpv4Literal(peer) || isIpv6Literal(peer) || isHostname(peer)) return "";
  return "is not a hostname, an IPv4 or an IPv6 address";
}

/// What is wrong with an interface name's spelling; "" when Linux could name an interface so.
std::string interfaceNameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() >= IFNAMSIZ) {
    return "is longer than " + std::to_string(IFNAMSIZ - 1) + " characters";
  }
  for (const char c : name) {
    const bool bad = c <= ' ' || c == '/' || c == ':' || c == '<' || c == '>' || c == '&' ||
                     c == '"' || c == '\'' || c == '$' || c == 0x7f;
    if (bad) return "is not an interface name";
  }
  return "";
}

bool usesIpv6(const DdsNetwork& network) {
  return std::any_of(network.peers.begin(), network.peers.end(), isIpv6Literal);
}

/// The peers Cyclone is given: network's, with this host first (processes on one host find each
/// other whatever the interface), each once.
std::vector<std::string> peersWithLocalhost(const DdsNetwork& network) {
  std::vector<std::string> peers{usesIpv6(network) ? "::1" : kLocalhost};
  for (const std::string& p : network.peers) {
    if (p == kLocalhost) continue;
    if (std::find(peers.begin(), peers.end(), p) == peers.end()) peers.push_back(p);
  }
  return peers;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

struct ConfigState {
  std::mutex mutex;
  bool decided = false;
  bool from_user = false;  // CYCLONEDDS_URI was set before Tether chose one
  std::string uri;
  std::string error;
};

ConfigState& configState() {
  static ConfigState state;
  return state;
}

/// Where Tether put its own configuration in CYCLONEDDS_URI, it says so in kTetherUriMark, so that
/// its child processes (which inherit both) know the configuration is Tether's, not the user's.
constexpr const char* kTetherUriMark = "TETHER_DDS_URI";
void setTetherUri(const std::string& uri) {
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  setenv(kTetherUriMark, uri.c_str(), 1);
}
/// CYCLONEDDS_URI holds what a Tether process put there (inherited), not the user's own.
bool uriIsTethers(const std::string& uri) {
  const char* mark = std::getenv(kTetherUriMark);
  return mark != nullptr && uri == mark;
}

/// The user's CYCLONEDDS_URI, or nullptr.
const char* userUri() {
  const char* set = std::getenv("CYCLONEDDS_URI");
  return set != nullptr && set[0] != '\0' ? set : nullptr;
}

/// Decides the default configuration (state locked).
void decideDefault(ConfigState& s) {
  s.decided = true;
  if (const char* set = userUri()) {
    s.from_user = true;
    s.uri = set;
    return;
  }
  const std::string path = defaultDdsConfigPath();
  if (path.empty()) {
    s.error =
        std::string("Cyclone DDS configuration not found: CYCLONEDDS_URI is not set and neither ") +
        kSourceConfig + " nor " + kInstalledConfig + " exists";
    return;
  }
  s.uri = "file://" + path;
  setTetherUri(s.uri);
}

/// The budget of routeCycloneLog(). Cyclone calls write() from any of its threads (holding its own
/// log lock for reading), hence the mutex, and from a real-time loop's own (a writer's failed send
/// when the network path is cut, at the loop's rate): that thread only counts its line, lock-free,
/// and the next line of another thread, or the exit, tells the count. Never destroyed: Cyclone may
/// log until the process ends.
class CycloneLogBudget {
 public:
  static constexpr TimeNs kSummaryInterval = 5 * kNsPerSecond;

  void write(const dds_log_data_t& data) {
    const bool error = (data.priority & (DDS_LC_FATAL | DDS_LC_ERROR)) != 0;
    if (onRealtimeThread()) {
      (error ? realtime_errors_ : realtime_others_).fetch_add(1, std::memory_order_relaxed);
      return;
    }
    std::string_view message(data.message, data.size);
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
      message.remove_suffix(1);
    }
    const spdlog::level::level_enum level =
        error                                   ? spdlog::level::err
        : (data.priority & DDS_LC_WARNING) != 0 ? spdlog::level::warn
        : (data.priority & DDS_LC_INFO) != 0    ? spdlog::level::info
                                                : spdlog::level::debug;
    std::lock_guard lock(mutex_);
    const TimeNs now = clock_.now();
    takeRealtime(now);
    Lane& lane = error ? errors_ : others_;
    if (lane.suppressed > 0 && now - lane.first_suppressed >= kSummaryInterval) {
      spdlog::log(lane.level,
                  "Cyclone DDS: {} more log lines suppressed in the last {:.0f} s (last: {})",
                  lane.suppressed, nsToSeconds(now - lane.first_suppressed), lane.last);
      lane.suppressed = 0;
    }
    if (now - lane.second_start >= kNsPerSecond) {
      lane.second_start = now;
      lane.lines = 0;
    }
    if (lane.lines < kCycloneLogLinesPerSecond) {
      ++lane.lines;
      ++forwarded_;
      spdlog::log(level, "Cyclone DDS: {}", message);
      return;
    }
    if (lane.suppressed == 0) lane.first_suppressed = now;
    ++lane.suppressed;
    ++suppressed_;
    lane.level = level;
    const std::size_t n = std::min(message.size(), sizeof(lane.last) - 1);
    std::memcpy(lane.last, message.data(), n);
    lane.last[n] = '\0';
  }

  /// Logs the lines each lane holds back since its last summary (at the process's exit: those
  /// of a flood's last seconds are otherwise never told).
  void flush() {
    std::lock_guard lock(mutex_);
    const TimeNs now = clock_.now();
    takeRealtime(now);
    for (Lane* lane : {&errors_, &others_}) {
      if (lane->suppressed == 0) continue;
      spdlog::log(lane->level,
                  "Cyclone DDS: {} more log lines suppressed in the last {:.0f} s (last: {})",
                  lane->suppressed, nsToSeconds(now - lane->first_suppressed), lane->last);
      lane->suppressed = 0;
    }
  }

  CycloneLogCounts counts() {
    std::lock_guard lock(mutex_);
    takeRealtime(clock_.now());
    return {forwarded_, suppressed_};
  }

 private:
  /// The lines real-time threads counted since, as suppressed ones of their lanes (mutex_ held).
  void takeRealtime(TimeNs now) {
    const std::pair<std::atomic<std::uint64_t>*, Lane*> lanes[] = {{&realtime_errors_, &errors_},
                                                                   {&realtime_others_, &others_}};
    for (const auto& [count, lane] : lanes) {
      const std::uint64_t n = count->exchange(0, std::memory_order_relaxed);
      if (n == 0) continue;
      if (lane->suppressed == 0) {
        lane->first_suppressed = now;
        lane->level = lane == &errors_ ? spdlog::level::err : spdlog::level::warn;
        std::snprintf(lane->last, sizeof(lane->last), "a line of a real-time loop's thread");
      }
      lane->suppressed += n;
      suppressed_ += n;
    }
  }

  struct Lane {
    TimeNs second_start = -kNsPerSecond;
    int lines = 0;
    std::uint64_t suppressed = 0;  // since first_suppressed
    TimeNs first_suppressed = 0;
    spdlog::level::level_enum level = spdlog::level::warn;
    char last[200] = {};  // the last suppressed line, truncated
  };
  std::mutex mutex_;
  SteadyClock clock_;
  Lane errors_;
  Lane others_;
  std::uint64_t forwarded_ = 0;
  std::uint64_t suppressed_ = 0;
  std::atomic<std::uint64_t> realtime_errors_{0}, realtime_others_{0};
};

CycloneLogBudget& cycloneLogBudget() {
  static CycloneLogBudget* budget = new CycloneLogBudget;  // never destroyed, see above
  return *budget;
}

void writeCycloneLog(void* budget, const dds_log_data_t* data) {
  static_cast<CycloneLogBudget*>(budget)->write(*data);
}

}  // namespace

void routeCycloneLog() {
  static std::once_flag once;
  std::call_once(once, [] {
    bool from_user = false;
    {
      ConfigState& s = configState();
      std::lock_guard lock(s.mutex);
      from_user = s.from_user;
    }
    // The same function and argument for both sinks: Cyclone then writes a line that is both
    // logged and traced once.
    dds_set_log_sink(&writeCycloneLog, &cycloneLogBudget());
    // The held-back count is told at exit too. spdlog's registry exists before this handler is
    // registered, so it is destroyed after the handler runs.
    spdlog::default_logger();
    std::atexit([] { cycloneLogBudget().flush(); });
    // A configuration of the user's may trace to a file or stderr at any verbosity: a flood of
    // malformed samples from a peer would then grow that output without bound. Its trace goes
    // through the budget too unless the user asks for Cyclone's own output.
    const char* raw = std::getenv("TETHER_DDS_RAW_TRACE");
    if (from_user && raw != nullptr && std::string(raw) == "1") {
      spdlog::warn(
          "Cyclone DDS: TETHER_DDS_RAW_TRACE=1: Cyclone writes the tracing of CYCLONEDDS_URI "
          "itself, outside Tether's log budget (a peer's flood can grow it without bound)");
      return;
    }
    dds_set_trace_sink(&writeCycloneLog, &cycloneLogBudget());
    if (from_user && !uriIsTethers(userUri() != nullptr ? userUri() : "")) {
      spdlog::info(
          "Cyclone DDS: the tracing that CYCLONEDDS_URI configures goes through Tether's log "
          "budget ({} lines/s of warnings and as many of errors, the rest counted), not to the "
          "file or stream it names, so that a peer's flood cannot grow it without bound "
          "(TETHER_DDS_RAW_TRACE=1 lets Cyclone write it itself)",
          kCycloneLogLinesPerSecond);
    }
  });
}

CycloneLogCounts cycloneLogCounts() {
  return cycloneLogBudget().counts();
}

DdsDiscovery ddsDiscovery(const DdsNetwork& network) {
  const bool only_localhost = std::all_of(network.peers.begin(), network.peers.end(),
                                          [](const std::string& p) { return p == kLocalhost; });
  if (!only_localhost) return DdsDiscovery::kUnicast;
  return network.interface == "lo" ? DdsDiscovery::kLoopback : DdsDiscovery::kMulticast;
}

const char* toString(DdsDiscovery discovery) {
  switch (discovery) {
    case DdsDiscovery::kLoopback:
      return "loopback";
    case DdsDiscovery::kUnicast:
      return "unicast";
    case DdsDiscovery::kMulticast:
      return "multicast";
  }
  return "?";
}

DdsNetworkRequest DdsNetworkRequest::over(const DdsNetworkRequest& fallback) const {
  DdsNetworkRequest r;
  r.interface = interface.empty() ? fallback.interface : interface;
  r.peers = peers.empty() ? fallback.peers : peers;
  return r;
}

std::optional<DdsNetwork> DdsNetworkRequest::network() const {
  if (empty()) return std::nullopt;
  DdsNetwork n;
  n.interface = !interface.empty() ? interface : "auto";
  if (!peers.empty()) n.peers = peers;
  return n;
}

std::vector<std::string> networkInterfaceNames() {
  std::vector<std::string> names;
  if (struct if_nameindex* all = if_nameindex()) {
    for (const struct if_nameindex* i = all; i->if_index != 0; ++i) names.emplace_back(i->if_name);
    if_freenameindex(all);
  }
  return names;
}

void validateDdsNetwork(const DdsNetwork& network) {
  if (network.interface != "auto") {
    if (const std::string problem = interfaceNameProblem(network.interface); !problem.empty()) {
      throw DdsNetworkError("--interface '" + network.interface + "' " + problem);
    }
    if (if_nametoindex(network.interface.c_str()) == 0) {
      throw DdsNetworkError("--interface '" + network.interface +
                            "': no such network interface on this host (it has: " +
                            joined(networkInterfaceNames()) + ")");
    }
  }
  if (network.peers.empty()) throw DdsNetworkError("--peer: no peer given");
  for (const std::string& peer : network.peers) {
    if (const std::string problem = peerProblem(peer); !problem.empty()) {
      throw DdsNetworkError("--peer '" + peer + "' " + problem);
    }
  }
  const bool v4 = std::any_of(network.peers.begin(), network.peers.end(), isIpv4Literal);
  if (v4 && usesIpv6(network)) {
    throw DdsNetworkError("--peer " + joined(network.peers) +
                          ": IPv4 and IPv6 addresses mixed (Cyclone uses one of the two)");
  }
}

std::string ddsConfigXml(const DdsNetwork& network) {
  const DdsDiscovery discovery = ddsDiscovery(network);
  std::string xml = "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain id=\"any\"><General>";
  xml += "<Interfaces>";
  xml += network.interface == "auto" ? "<NetworkInterface autodetermine=\"true\"/>"
                                     : "<NetworkInterface name=\"" + network.interface + "\"/>";
  xml += "</Interfaces>";
  if (discovery != DdsDiscovery::kMulticast) xml += "<AllowMulticast>false</AllowMulticast>";
  if (usesIpv6(network)) xml += "<Transport>udp6</Transport>";
  xml += "</General><Discovery>";
  // Fixed ports (7410 + 2 i for participant index i) even with multicast: a firewall can open them.
  xml += "<ParticipantIndex>auto</ParticipantIndex>";
  xml += "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>";
  if (discovery != DdsDiscovery::kMulticast) {
    xml += "<Peers>";
    for (const std::string& peer : peersWithLocalhost(network)) {
      xml += "<Peer address=\"" + peer + "\"/>";
    }
    xml += "</Peers>";
  }
  xml += "</Discovery>";
  // Reliable writers back their heartbeats off while nobody acknowledges (up to 8 s by default):
  // after a cut path, a lost control request or grant would then wait that long to be repaired.
  // 200 ms at most: the session resumes within a second of the restore.
  xml += "<Internal><HeartbeatInterval max=\"200 ms\">100 ms</HeartbeatInterval></Internal>";
  xml += "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile>";
  xml += "</Tracing></Domain></CycloneDDS>";
  return xml;
}

std::string defaultDdsConfigPath() {
  std::error_code ec;
  if (std::filesystem::is_regular_file(kSourceConfig, ec)) return kSourceConfig;
  if (std::filesystem::is_regular_file(kInstalledConfig, ec)) return kInstalledConfig;
  return "";
}

std::string useTetherDdsConfig() {
  ConfigState& s = configState();
  std::lock_guard lock(s.mutex);
  if (!s.decided) decideDefault(s);
  if (!s.error.empty()) throw std::runtime_error(s.error);
  return s.uri;
}

std::string useTetherDdsConfig(const DdsNetwork& network, const std::string& program) {
  validateDdsNetwork(network);
  ConfigState& s = configState();
  std::lock_guard lock(s.mutex);
  const DdsDiscovery discovery = ddsDiscovery(network);
  if (!s.decided && (discovery == DdsDiscovery::kLoopback || userUri() != nullptr)) {
    decideDefault(s);
    if (s.from_user) {
      std::fprintf(stderr,
                   "%s: --peer/--interface (interface %s, peers %s) are ignored because "
                   "CYCLONEDDS_URI is set\n",
                   program.c_str(), network.interface.c_str(), joined(network.peers).c_str());
    }
  } else if (!s.decided) {
    s.decided = true;
    s.uri = ddsConfigXml(network);
    setTetherUri(s.uri);
  } else if (!s.from_user) {
    const std::string wanted = discovery == DdsDiscovery::kLoopback
                                   ? "file://" + defaultDdsConfigPath()
                                   : ddsConfigXml(network);
    if (s.uri != wanted) {
      throw std::logic_error(
          "useTetherDdsConfig(network) after another DDS configuration took effect");
    }
  }
  if (!s.error.empty()) throw std::runtime_error(s.error);
  return s.uri;
}

DdsNetworkRequest readDdsNetwork(const ConfigNode& network) {
  DdsNetworkRequest r;
  if (network.has("interface")) {
    r.interface = network.get<std::string>("interface");
    if (r.interface != "auto") {
      if (const std::string problem = interfaceNameProblem(r.interface); !problem.empty()) {
        network.fail("interface", problem + " (got '" + r.interface + "')");
      }
    }
  }
  if (network.has("peers")) {
    r.peers = network.get<std::vector<std::string>>("peers");
    if (r.peers.empty()) network.fail("peers", "must name at least one host (got [])");
    for (const std::string& peer : r.peers) {
      if (const std::string problem = peerProblem(peer); !problem.empty()) {
        network.fail("peers", problem + " (got '" + peer + "')");
      }
    }
  }
  return r;
}

}  // namespace tether
