#include "protocol/wire_version.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "common/log.hpp"

namespace tether {
namespace {

/// What the versioned streams' types gained in `version` over the version before.
const char* addedIn(std::uint32_t version) {
  switch (version) {
    case 2:
      return "the passivity energy fields";
    case 3:
      return "the rotational passivity energy fields";
    case 4:
      return "the base command";
    default:
      return "the fields of later wire versions";
  }
}

/// What a peer of `version` lacks: the additions of every later version up to this build's.
std::string missingSince(std::uint32_t version) {
  std::string missing;
  for (std::uint32_t v = version + 1; v <= kWireVersion; ++v) {
    if (!missing.empty()) missing += v == kWireVersion ? " and " : ", ";
    missing += addedIn(v);
  }
  return missing;
}

/// Targets are written by operator stations, wrenches by robot servers.
WirePeer peerOf(Stream stream, bool writes) {
  const bool operator_side = stream == Stream::kTarget ? writes : !writes;
  return operator_side ? WirePeer::kOperatorStation : WirePeer::kRobotServer;
}

std::string describe(const WireVersionRefusal& r) {
  const std::string peer =
      fmt::format("{} {} speaking Tether wire version {} (participant {}, {} {}",
                  r.peer == WirePeer::kOperatorStation ? "an" : "a", wirePeerName(r.peer),
                  r.version, r.participant.str(), r.writes ? "writes" : "reads", r.topic);
  if (r.version < kWireVersion) {
    return fmt::format("refused {} without {}): upgrade it to wire version {}", peer,
                       missingSince(r.version), kWireVersion);
  }
  return fmt::format(
      "refused {}, a layout this build (wire version {}) does not know): upgrade this side to "
      "wire version {}",
      peer, kWireVersion, r.version);
}

}  // namespace

const char* wirePeerName(WirePeer peer) {
  switch (peer) {
    case WirePeer::kOperatorStation:
      return "operator station";
    case WirePeer::kRobotServer:
      return "robot_server";
  }
  return "unknown";
}

std::optional<WireVersionRefusal> wireVersionRefusal(std::string_view robot, std::string_view topic,
                                                     const Guid& participant, bool writes) {
  const std::optional<TopicWireVersion> named = topicWireVersion(robot, topic);
  if (!named || named->version == kWireVersion) return std::nullopt;
  WireVersionRefusal r;
  r.participant = participant;
  r.topic = std::string(topic);
  r.stream = named->stream;
  r.version = named->version;
  r.writes = writes;
  r.peer = peerOf(named->stream, writes);
  r.description = describe(r);
  return r;
}

WireVersionWatch::WireVersionWatch(const Participant& participant, std::string robot,
                                   std::string program)
    : robot_(std::move(robot)), program_(std::move(program)) {
  refusals_.reserve(8);
  present_.reserve(8);
  publications_ = createReader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, &onPublications);
  subscriptions_ = createReader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, &onSubscriptions);
  // The endpoints known before the listeners were in place.
  drain(publications_.get(), true);
  drain(subscriptions_.get(), false);
}

WireVersionWatch::~WireVersionWatch() {
  subscriptions_.reset();
  publications_.reset();
}

Entity WireVersionWatch::createReader(const Participant& participant, dds_entity_t builtin_topic,
                                      dds_on_data_available_fn on_data) {
  dds_listener_t* listener = dds_create_listener(this);
  dds_lset_data_available(listener, on_data);
  const dds_entity_t reader =
      dds_create_reader(participant.handle(), builtin_topic, nullptr, listener);
  dds_delete_listener(listener);
  return Entity(checkEntity(reader, builtin_topic == DDS_BUILTIN_TOPIC_DCPSPUBLICATION
                                        ? "create reader of the built-in topic DCPSPublication"
                                        : "create reader of the built-in topic DCPSSubscription"));
}

void WireVersionWatch::onPublications(dds_entity_t reader, void* arg) {
  static_cast<WireVersionWatch*>(arg)->drain(reader, true);
}

void WireVersionWatch::onSubscriptions(dds_entity_t reader, void* arg) {
  static_cast<WireVersionWatch*>(arg)->drain(reader, false);
}

void WireVersionWatch::drain(dds_entity_t reader, bool writes) {
  constexpr std::uint32_t kBatch = 16;
  std::vector<std::string> said;
  {
    std::lock_guard lock(mutex_);
    for (;;) {
      void* samples[kBatch] = {};  // null: Cyclone lends the samples
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (noteLocked(static_cast<const dds_builtintopic_endpoint_t*>(samples[i]), infos[i],
                       writes)) {
          said.push_back(program_ + ": " + refusals_.back().description);
        }
      }
      dds_return_loan(reader, samples, n);
      if (static_cast<std::uint32_t>(n) < kBatch) break;
    }
  }
  for (const std::string& line : said) spdlog::error("{}", line);
}

bool WireVersionWatch::noteLocked(const dds_builtintopic_endpoint_t* endpoint,
                                  const dds_sample_info_t& info, bool writes) {
  const auto same = [&](const PresentEndpoint& p) {
    return p.instance == info.instance_handle && p.writes == writes;
  };
  const auto known = std::find_if(present_.begin(), present_.end(), same);
  if (!info.valid_data || info.instance_state != DDS_IST_ALIVE) {
    // The endpoint was deleted, or its participant lost.
    if (known != present_.end()) {
      present_count_[static_cast<std::size_t>(known->peer)].fetch_sub(1, std::memory_order_release);
      present_.erase(known);
    }
    return false;
  }
  if (endpoint == nullptr || endpoint->topic_name == nullptr) return false;
  std::optional<WireVersionRefusal> refusal =
      wireVersionRefusal(robot_, endpoint->topic_name, guidOf(endpoint->participant_key), writes);
  if (!refusal) return false;
  if (known == present_.end()) {
    present_.push_back({info.instance_handle, writes, refusal->peer});
    present_count_[static_cast<std::size_t>(refusal->peer)].fetch_add(1, std::memory_order_release);
  }
  for (const WireVersionRefusal& r : refusals_) {
    if (r.participant == refusal->participant && r.topic == refusal->topic) return false;
  }
  refusals_.push_back(std::move(*refusal));
  count_.fetch_add(1, std::memory_order_release);
  return true;
}

bool WireVersionWatch::newest(WirePeer peer, WireVersionRefusal& out) const {
  std::lock_guard lock(mutex_);
  for (auto r = refusals_.rbegin(); r != refusals_.rend(); ++r) {
    if (r->peer != peer) continue;
    out = *r;
    return true;
  }
  return false;
}

std::vector<WireVersionRefusal> WireVersionWatch::refusals() const {
  std::lock_guard lock(mutex_);
  return refusals_;
}

}  // namespace tether
