// An adversarial DDS peer for test_adversarial_streams: on one topic of tether::EmergencyStop it
// writes, every millisecond for the given time, one valid sample (source "real") and `flood`
// samples whose 100-character source exceeds Tether's bound (each fails the reader's
// deserialisation, and Cyclone logs a warning for each). Best effort, volatile, keep last 1.
// Prints "valid <n> malformed <m>" when done; exit code 0, 2 on bad arguments, 3 when no reader
// matched within 10 s.
//   tether_hostile_peer <domain> <topic> <seconds> <flood per ms>

#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <dds/dds.h>

#include "hostile.h"

namespace {

long long monotonicNs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s <domain> <topic> <seconds> <flood per ms>\n", argv[0]);
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const char* topic_name = argv[2];
  const double seconds = std::atof(argv[3]);
  const int flood = std::atoi(argv[4]);
  if (seconds <= 0.0 || seconds > 10.0 || flood < 0 || flood > 10) {
    std::fprintf(stderr, "%s: seconds in (0, 10], flood in [0, 10]\n", argv[0]);
    return 2;
  }
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) return 2;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t topic =
      dds_create_topic(participant, &tether_EmergencyStop_desc, topic_name, qos, nullptr);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (topic < 0 || writer < 0) return 2;

  const long long match_deadline = monotonicNs() + 10'000'000'000LL;
  for (;;) {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer, &st);
    if (st.current_count > 0) break;
    if (monotonicNs() > match_deadline) return 3;
    dds_sleepfor(DDS_MSECS(10));
  }
  dds_sleepfor(DDS_MSECS(200));  // let the reader's side finish matching too

  tether_EmergencyStop valid{};
  std::strcpy(valid.source, "real");
  tether_EmergencyStop malformed{};
  std::memset(malformed.source, 'x', 100);
  unsigned long long valid_sent = 0;
  unsigned long long malformed_sent = 0;
  const long long start = monotonicNs();
  const long long end = start + static_cast<long long>(seconds * 1e9);
  for (long long tick = start; tick < end; tick += 1'000'000) {
    valid.seq = ++valid_sent;
    valid.stamp_ns = monotonicNs();
    dds_write(writer, &valid);
    for (int i = 0; i < flood; ++i) {
      malformed.seq = ++malformed_sent;
      dds_write(writer, &malformed);
    }
    const long long wait = tick + 1'000'000 - monotonicNs();
    if (wait > 0) dds_sleepfor(wait);
  }
  dds_sleepfor(DDS_MSECS(200));  // the last samples leave before the writer goes
  std::printf("valid %llu malformed %llu\n", valid_sent, malformed_sent);
  std::fflush(stdout);
  dds_delete(participant);
  return 0;
}
