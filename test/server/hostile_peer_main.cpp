// An adversarial DDS peer for the flood tests: on each given topic it writes, every millisecond
// for the given time, `flood` samples that fail the reader's deserialisation (Cyclone logs a
// warning for each), and with --valid one valid sample too (EmergencyStop only: source "real").
// A topic is given as KIND:TOPIC:
//   estop:T            tether::EmergencyStop whose 100-character source exceeds Tether's bound
//   control_request:T  tether::ControlRequest whose 100-character operator_id exceeds it
//   tether::X:T        eight bytes under the type name tether::X (any of Tether's unkeyed types)
// The writers are reliable, transient-local, keep-last 1, with a 1 ms deadline and a 100 ms
// automatic lease, so that they match every reader of Tether's (whatever its QoS asks).
// Prints "valid <n> malformed <m>" when done (totals over the topics); exit code 0, 2 on bad
// arguments, 3 when a topic had no reader within 10 s (named on stderr).
//   tether_hostile_peer <domain> <seconds> <flood per ms> [--valid] KIND:TOPIC...

#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <dds/dds.h>

#include "hostile.h"

namespace {

long long monotonicNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}

enum class Kind { kEstop, kControlRequest, kJunk };

struct Flooded {
  Kind kind = Kind::kJunk;
  std::string topic;
  std::string type_name;                         // kJunk: the impersonated type
  std::unique_ptr<dds_topic_descriptor_t> desc;  // kJunk: Junk's descriptor under that name
  dds_entity_t writer = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "usage: %s <domain> <seconds> <flood per ms> [--valid] KIND:TOPIC...\n";
  if (argc < 5) {
    std::fprintf(stderr, usage, argv[0]);
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const double seconds = std::atof(argv[2]);
  const int flood = std::atoi(argv[3]);
  if (seconds <= 0.0 || seconds > 10.0 || flood < 0 || flood > 10) {
    std::fprintf(stderr, "%s: seconds in (0, 10], flood in [0, 10]\n", argv[0]);
    return 2;
  }
  bool valid_too = false;
  std::vector<Flooded> flooded;
  for (int i = 4; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--valid") {
      valid_too = true;
      continue;
    }
    const std::size_t colon = arg.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == arg.size()) {
      std::fprintf(stderr, "%s: '%s' is not KIND:TOPIC\n", argv[0], arg.c_str());
      return 2;
    }
    Flooded f;
    f.topic = arg.substr(colon + 1);
    const std::string kind = arg.substr(0, colon);
    if (kind == "estop") {
      f.kind = Kind::kEstop;
    } else if (kind == "control_request") {
      f.kind = Kind::kControlRequest;
    } else if (kind.rfind("tether::", 0) == 0 && kind.size() > 8) {
      f.kind = Kind::kJunk;
      f.type_name = kind;
    } else {
      std::fprintf(stderr, "%s: kind '%s' is none of estop, control_request, tether::<Type>\n",
                   argv[0], kind.c_str());
      return 2;
    }
    flooded.push_back(std::move(f));
  }
  if (flooded.empty()) {
    std::fprintf(stderr, usage, argv[0]);
    return 2;
  }

  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) return 2;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(10));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_deadline(qos, DDS_MSECS(1));
  dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(100));
  for (Flooded& f : flooded) {
    const dds_topic_descriptor_t* desc = &tether_EmergencyStop_desc;
    if (f.kind == Kind::kControlRequest) desc = &tether_ControlRequest_desc;
    if (f.kind == Kind::kJunk) {
      f.desc = std::make_unique<dds_topic_descriptor_t>(tether_Junk_desc);
      f.desc->m_typename = f.type_name.c_str();
      desc = f.desc.get();
    }
    const dds_entity_t topic = dds_create_topic(participant, desc, f.topic.c_str(), qos, nullptr);
    f.writer = topic < 0 ? topic : dds_create_writer(participant, topic, qos, nullptr);
    if (topic < 0 || f.writer < 0) {
      std::fprintf(stderr, "%s: cannot write %s: %s\n", argv[0], f.topic.c_str(),
                   dds_strretcode(topic < 0 ? topic : f.writer));
      return 2;
    }
  }
  dds_delete_qos(qos);

  const long long match_deadline = monotonicNs() + 10'000'000'000LL;
  for (const Flooded& f : flooded) {
    for (;;) {
      dds_publication_matched_status_t st{};
      dds_get_publication_matched_status(f.writer, &st);
      if (st.current_count > 0) break;
      if (monotonicNs() > match_deadline) {
        std::fprintf(stderr, "%s: no reader of %s within 10 s\n", argv[0], f.topic.c_str());
        return 3;
      }
      dds_sleepfor(DDS_MSECS(10));
    }
  }
  dds_sleepfor(DDS_MSECS(200));  // let the readers' side finish matching too

  tether_EmergencyStop valid{};
  std::strcpy(valid.source, "real");
  tether_EmergencyStop bad_estop{};
  std::memset(bad_estop.source, 'x', 100);
  tether_ControlRequest bad_request{};
  std::memset(bad_request.operator_id, 'x', 100);
  tether_Junk junk{};
  unsigned long long valid_sent = 0;
  unsigned long long malformed_sent = 0;
  const long long start = monotonicNs();
  const long long end = start + static_cast<long long>(seconds * 1e9);
  for (long long tick = start; tick < end; tick += 1'000'000) {
    for (const Flooded& f : flooded) {
      if (valid_too && f.kind == Kind::kEstop) {
        valid.seq = ++valid_sent;
        valid.stamp_ns = monotonicNs();
        dds_write(f.writer, &valid);
      }
      for (int i = 0; i < flood; ++i) {
        ++malformed_sent;
        switch (f.kind) {
          case Kind::kEstop:
            bad_estop.seq = malformed_sent;
            dds_write(f.writer, &bad_estop);
            break;
          case Kind::kControlRequest:
            bad_request.seq = malformed_sent;
            dds_write(f.writer, &bad_request);
            break;
          case Kind::kJunk:
            junk.seq = malformed_sent;
            dds_write(f.writer, &junk);
            break;
        }
      }
    }
    const long long wait = tick + 1'000'000 - monotonicNs();
    if (wait > 0) dds_sleepfor(wait);
  }
  dds_sleepfor(DDS_MSECS(200));  // the last samples leave before the writers go
  std::printf("valid %llu malformed %llu\n", valid_sent, malformed_sent);
  std::fflush(stdout);
  dds_delete(participant);
  return 0;
}
