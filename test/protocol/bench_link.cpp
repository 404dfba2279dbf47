// bench_link: one-way latency of TeleopTarget between two real processes on loopback at 1 kHz
// (this process sends; a copy of itself started with --peer echoes each target in a
// WrenchFeedback carrying the target's send stamp and the peer's reception stamp), against
// ddsperf's ping-pong half round trip with the same payload size on the same Cyclone configuration,
// run at the same time so both see the same load. Target: median ratio <= 1.5.
// Two cases: target_stream takes samples inline (Reader::onData, on Cyclone's receive thread),
// target_stream_waitset through a ReceiveThread on both ends. median_ratio is Tether's one-way
// median over ddsperf's half round trip; half_rtt_ratio compares half round trips on both sides.
// With --secure, a third case target_stream_secure: the inline case again with DDS Security on
// both ends (a PKI made by deploy/security/make-pki.sh in a temporary folder; governance: encrypted
// payload, signed submessages with origin authentication, protected discovery and liveliness);
// median_ratio_vs_plain is its median over that of a plain inline stream run at the same time (both
// written on the same 1 kHz tick, after ddsperf has finished), so both see the same load.
//   bench_link [--seconds 10] [--quick] [--json] [--secure]
// --quick: 1 s per case (for the suite; ddsperf still needs its 12 s of margin); --json: one JSON
// object on stdout, nothing else there.

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "protocol/dds.hpp"
#include "protocol/dds_config.hpp"
#include "test/protocol/child_process.hpp"
#include "test/protocol/dds_test_util.hpp"
#include "test/protocol/peer.hpp"
#include "tether_source_paths.hpp"

namespace {

using namespace tether;

constexpr dds_domainid_t kDomain = 180;
constexpr dds_domainid_t kDdsperfDomain = 181;
constexpr dds_domainid_t kSecureDomain = 198;
constexpr unsigned long long kProbeSeq = 1'000'000;  // sequence numbers of readiness probes

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

std::string selfPath() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw std::runtime_error("bench_link: cannot read /proc/self/exe");
  buf[n] = '\0';
  return buf;
}

struct TargetFigures {
  std::vector<double> one_way_us;
  std::vector<double> rtt_us;
  int sent = 0;
};

/// reception: how both ends take samples, "listener" (inline, on Cyclone's receive thread) or
/// "waitset" (a ReceiveThread).
TargetFigures measureTargetStream(double seconds, const std::string& reception) {
  test::ChildProcess robot({selfPath(), "--peer", "echo", "--domain", std::to_string(kDomain),
                            "--seconds", "600", "--reception", reception});
  SteadyClock clock;
  const int warmup = 500;
  const int count = static_cast<int>(seconds * 1000.0);
  TargetFigures f;
  f.one_way_us.reserve(static_cast<std::size_t>(count));
  f.rtt_us.reserve(static_cast<std::size_t>(count));
  std::mutex mutex;
  auto on_feedback = [&](const tether_WrenchFeedback& fb, const dds_sample_info_t&) {
    const TimeNs now = clock.now();
    if (fb.applied_target_seq <= static_cast<std::uint64_t>(warmup)) return;
    std::lock_guard lock(mutex);
    f.one_way_us.push_back(
        static_cast<double>(fb.applied_target_received_ns - fb.applied_target_stamp_ns) * 1e-3);
    f.rtt_us.push_back(static_cast<double>(now - fb.applied_target_stamp_ns) * 1e-3);
  };
  {
    Participant participant(kDomain);
    Topic<tether_TeleopTarget> target_topic(participant, "sim");
    Topic<tether_WrenchFeedback> wrench_topic(participant, "sim");
    Writer<tether_TeleopTarget> targets(participant, target_topic);
    Reader<tether_WrenchFeedback> wrenches(participant, wrench_topic);
    ReceiveThread receive(participant);
    if (reception == "listener") {
      wrenches.onData(on_feedback);
    } else {
      receive.add(wrenches, on_feedback);
      receive.start();
    }
    if (!test::waitFor(
            [&] { return targets.matchedReaders() > 0 && wrenches.matchedWriters() > 0; }, 30.0)) {
      throw std::runtime_error("bench_link: the echo peer was not discovered within 30 s");
    }
    tether_TeleopTarget t{};
    const TimeNs start = clock.now();
    for (int k = 1; k <= warmup + count; ++k) {
      clock.sleepUntil(start + static_cast<TimeNs>(k) * 1'000'000);
      test::senderTarget(static_cast<unsigned long long>(k), t);
      t.stamp_ns = clock.now();
      targets.write(t);
    }
    clock.sleepUntil(clock.now() + 200'000'000);
    receive.stop();
  }  // the participant and its listeners are gone before f is read
  f.sent = count;
  return f;
}

/// One operator end of a target stream against an echo peer (inline reception on both ends),
/// plain or, with a PKI folder, secure on both ends.
class EchoLink {
 public:
  EchoLink(dds_domainid_t domain, const std::string& pki, int warmup, int count)
      : robot_(peerArgs(domain, pki)),
        warmup_(warmup),
        participant_(pki.empty() ? Participant(domain)
                                 : Participant(domain, SecurityOptions::fromPkiDir(
                                                           pki, "operator_station"))),
        target_topic_(participant_, "sim"),
        wrench_topic_(participant_, "sim"),
        targets_(participant_, target_topic_),
        wrenches_(participant_, wrench_topic_) {
    f_.one_way_us.reserve(static_cast<std::size_t>(count));
    f_.rtt_us.reserve(static_cast<std::size_t>(count));
    f_.sent = count;
    wrenches_.onData([this](const tether_WrenchFeedback& fb, const dds_sample_info_t&) {
      const TimeNs now = clock_.now();
      echoed_.store(true);
      if (fb.applied_target_seq <= static_cast<std::uint64_t>(warmup_) ||
          fb.applied_target_seq >= kProbeSeq) {
        return;
      }
      std::lock_guard lock(mutex_);
      f_.one_way_us.push_back(
          static_cast<double>(fb.applied_target_received_ns - fb.applied_target_stamp_ns) * 1e-3);
      f_.rtt_us.push_back(static_cast<double>(now - fb.applied_target_stamp_ns) * 1e-3);
    });
  }
  bool matched() const { return targets_.matchedReaders() > 0 && wrenches_.matchedWriters() > 0; }
  bool echoed() const { return echoed_.load(); }
  void send(unsigned long long seq) {
    test::senderTarget(seq, t_);
    t_.stamp_ns = clock_.now();
    targets_.write(t_);
  }
  TargetFigures figures() {
    std::lock_guard lock(mutex_);
    return f_;
  }

 private:
  static std::vector<std::string> peerArgs(dds_domainid_t domain, const std::string& pki) {
    std::vector<std::string> a{
        selfPath(),  "--peer", "echo",        "--domain", std::to_string(domain),
        "--seconds", "600",    "--reception", "listener"};
    if (!pki.empty()) {
      for (const char* x : {"--pki", pki.c_str(), "--participant", "robot_server"}) a.push_back(x);
    }
    return a;
  }

  test::ChildProcess robot_;
  SteadyClock clock_;
  int warmup_;
  std::mutex mutex_;
  TargetFigures f_;
  std::atomic<bool> echoed_{false};
  tether_TeleopTarget t_{};
  Participant participant_;
  Topic<tether_TeleopTarget> target_topic_;
  Topic<tether_WrenchFeedback> wrench_topic_;
  Writer<tether_TeleopTarget> targets_;
  Reader<tether_WrenchFeedback> wrenches_;  // last: deleted first, with its listener
};

/// The plain and the secure target stream at the same time, 1 kHz each, written on the same tick
/// (alternating which goes first), so both see exactly the same load.
std::pair<TargetFigures, TargetFigures> measurePlainAndSecure(double seconds,
                                                              const std::string& pki) {
  const int warmup = 500;
  const int count = static_cast<int>(seconds * 1000.0);
  EchoLink plain(kDomain, "", warmup, count);
  EchoLink secure(kSecureDomain, pki, warmup, count);
  SteadyClock clock;
  if (!test::waitFor([&] { return plain.matched() && secure.matched(); }, 30.0)) {
    throw std::runtime_error("bench_link: the echo peers were not discovered within 30 s");
  }
  // Matching precedes the key exchange: wait for the secure link to carry samples.
  const TimeNs ready_end = clock.now() + 10 * kNsPerSecond;
  unsigned long long probe = kProbeSeq;
  while (!(plain.echoed() && secure.echoed()) && clock.now() < ready_end) {
    clock.sleepUntil(clock.now() + 1'000'000);
    plain.send(probe);
    secure.send(probe);
    ++probe;
  }
  if (!secure.echoed()) throw std::runtime_error("bench_link: no secure echo within 10 s");
  const TimeNs start = clock.now();
  for (int k = 1; k <= warmup + count; ++k) {
    clock.sleepUntil(start + static_cast<TimeNs>(k) * 1'000'000);
    const auto seq = static_cast<unsigned long long>(k);
    if (k % 2 == 0) {
      plain.send(seq);
      secure.send(seq);
    } else {
      secure.send(seq);
      plain.send(seq);
    }
  }
  clock.sleepUntil(clock.now() + 200'000'000);
  return {plain.figures(), secure.figures()};
}

/// ddsperf pong and ping (1 kHz, best effort, `size` bytes) running alongside Tether's own
/// measurement, so both see the same load on a shared machine.
class Ddsperf {
 public:
  Ddsperf(double seconds, std::size_t size)
      : out_path_("/tmp/bench_link_ddsperf_" + std::to_string(getpid()) + ".txt"),
        start_(clock_.now()),
        pong_({"ddsperf", "-i", std::to_string(kDdsperfDomain), "-u", "-D",
               std::to_string(static_cast<int>(seconds) + 60), "pong"},
              true, "/dev/null"),
        ping_({"ddsperf", "-i", std::to_string(kDdsperfDomain), "-u", "-Qminmatch:1",
               "-Qinitwait:20", "-D", std::to_string(static_cast<int>(seconds)), "ping", "1kHz",
               "size", std::to_string(size)},
              true, out_path_) {}
  ~Ddsperf() { std::remove(out_path_.c_str()); }

  /// Waits for ddsperf to finish and returns the per-second half-round-trip medians and 99th
  /// percentiles (us) it printed for seconds that ended within [from, to] of clock_.
  void finish(TimeNs from, TimeNs to, std::vector<double>& medians, std::vector<double>& p99s) {
    if (ping_.wait(600.0) != 0) throw std::runtime_error("bench_link: ddsperf ping failed");
    pong_.terminate();
    std::ifstream in(out_path_);
    std::string line;
    while (std::getline(in, line)) {
      // "[pid] 3.000  host:pid size 168 mean 45.2us min 14.5us 50% 45.5us 90% 58.3us 99% 95.4us
      // ..."
      const std::size_t p50 = line.find(" 50% ");
      const std::size_t p99 = line.find(" 99% ");
      const std::size_t bracket = line.find("] ");
      if (line.find(" size ") == std::string::npos || p50 == std::string::npos ||
          p99 == std::string::npos || bracket == std::string::npos) {
        continue;
      }
      const TimeNs at = start_ + secondsToNs(std::atof(line.c_str() + bracket + 2));
      if (at - kNsPerSecond < from || at > to) continue;
      medians.push_back(std::atof(line.c_str() + p50 + 5));
      p99s.push_back(std::atof(line.c_str() + p99 + 5));
    }
    if (medians.empty()) {
      throw std::runtime_error("bench_link: no ddsperf round-trip statistics within the run");
    }
  }

 private:
  SteadyClock clock_;
  std::string out_path_;
  TimeNs start_;
  test::ChildProcess pong_;
  test::ChildProcess ping_;
};

/// deploy/security/make-pki.sh run into a temporary folder, removed afterwards.
struct TempPkiDir {
  TempPkiDir() {
    char pattern[] = "/tmp/bench_link_pki_XXXXXX";
    if (mkdtemp(pattern) == nullptr) throw std::runtime_error("bench_link: mkdtemp failed");
    dir = pattern;
    const std::string cmd =
        "bash " TETHER_SOURCE_DIR "/deploy/security/make-pki.sh --quiet --out '" + dir + "'";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("bench_link: failed: " + cmd);
  }
  ~TempPkiDir() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::filesystem::remove_all(dir + "-ca-private", ec);  // make-pki.sh's CA folder
  }
  std::string dir;
};

struct Summary {
  double median = 0.0, p99 = 0.0, max = 0.0, rtt_median = 0.0, echoed = 0.0;  // us, ratio
  std::size_t n = 0;
};

Summary summarize(const TargetFigures& f) {
  Summary s;
  s.median = quantile(f.one_way_us, 0.5);
  s.p99 = quantile(f.one_way_us, 0.99);
  s.max = f.one_way_us.empty() ? 0.0 : *std::max_element(f.one_way_us.begin(), f.one_way_us.end());
  s.rtt_median = quantile(f.rtt_us, 0.5);
  s.n = f.one_way_us.size();
  s.echoed = static_cast<double>(s.n) / static_cast<double>(f.sent);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::string(argv[1]) == "--peer") return test::runPeer(argc - 1, argv + 1);
  double seconds = 10.0;
  bool json = false;
  bool secure = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json")
      json = true;
    else if (a == "--secure")
      secure = true;
    else if (a == "--seconds" && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else if (a == "--quick")
      seconds = 1.0;
    else {
      std::fprintf(stderr, "usage: bench_link [--seconds S] [--quick] [--json] [--secure]\n");
      return 2;
    }
  }
  try {
    const std::string uri = useTetherDdsConfig();
    // Tether's types are plain aligned structs: their XCDR1 payload is exactly sizeof().
    const std::size_t payload = sizeof(tether_TeleopTarget);
    // ddsperf runs over Tether's plain cases (each: discovery, 0.5 s warm-up, `seconds`).
    SteadyClock clock;
    Ddsperf ddsperf(2.0 * seconds + 12.0, payload);
    std::unique_ptr<TempPkiDir> pki;
    if (secure) pki = std::make_unique<TempPkiDir>();
    clock.sleepUntil(clock.now() + 2 * kNsPerSecond);  // ddsperf's discovery
    const TimeNs from = clock.now();
    const Summary inline_rx = summarize(measureTargetStream(seconds, "listener"));
    const Summary thread_rx = summarize(measureTargetStream(seconds, "waitset"));
    const TimeNs to = clock.now();
    std::vector<double> ddsperf_medians, ddsperf_p99s;
    ddsperf.finish(from, to, ddsperf_medians, ddsperf_p99s);
    // After ddsperf: plain and secure streams at the same time, against each other.
    Summary plain_rx, secure_rx;
    if (secure) {
      const auto [p, q] = measurePlainAndSecure(seconds, pki->dir);
      plain_rx = summarize(p);
      secure_rx = summarize(q);
    }
    const double vs_plain = plain_rx.median > 0.0 ? secure_rx.median / plain_rx.median : 0.0;
    // ddsperf's ping statistics are already half round trips: it records (t_now - t_sent) / 2.
    const double ddsperf_median = quantile(ddsperf_medians, 0.5);
    const double ddsperf_p99 = quantile(ddsperf_p99s, 0.5);
    auto ratio = [&](const Summary& s) {
      return ddsperf_median > 0.0 ? s.median / ddsperf_median : 0.0;
    };
    auto half_ratio = [&](const Summary& s) {
      return ddsperf_median > 0.0 ? 0.5 * s.rtt_median / ddsperf_median : 0.0;
    };
    if (json) {
      auto print = [&](const char* name, const Summary& s, bool last) {
        std::printf("\"%s\": {\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": %.3f, ", name,
                    s.median, s.p99, s.max);
        std::printf(
            "\"rtt_median_us\": %.3f, \"ddsperf_median_us\": %.3f, \"ddsperf_p99_us\": %.3f, ",
            s.rtt_median, ddsperf_median, ddsperf_p99);
        std::printf("\"median_ratio\": %.3f, \"half_rtt_ratio\": %.3f, \"echoed_ratio\": %.4f}%s",
                    ratio(s), half_ratio(s), s.echoed, last ? "" : ", ");
      };
      std::printf("{");
      print("target_stream", inline_rx, false);
      print("target_stream_waitset", thread_rx, true);
      if (secure) {
        std::printf(
            ", \"target_stream_secure\": {\"median_us\": %.3f, \"p99_us\": %.3f, \"max_us\": "
            "%.3f, \"rtt_median_us\": %.3f, \"plain_median_us\": %.3f, "
            "\"median_ratio_vs_plain\": %.3f, \"echoed_ratio\": %.4f}",
            secure_rx.median, secure_rx.p99, secure_rx.max, secure_rx.rtt_median, plain_rx.median,
            vs_plain, secure_rx.echoed);
      }
      std::printf("}\n");
    } else {
      std::printf("bench_link: %s, TeleopTarget payload %zu bytes, 1 kHz, %.0f s per case\n",
                  uri.c_str(), payload, seconds);
      auto print = [&](const char* name, const Summary& s) {
        std::printf(
            "  %s: one-way median %.1f us, p99 %.1f us, max %.1f us; round trip median %.1f us; ",
            name, s.median, s.p99, s.max, s.rtt_median);
        std::printf("%zu echoed (%.1f %%); median ratio %.2f, half round trip ratio %.2f\n", s.n,
                    100.0 * s.echoed, ratio(s), half_ratio(s));
      };
      print("inline reception (onData)  ", inline_rx);
      print("waitset ReceiveThread      ", thread_rx);
      std::printf(
          "  ddsperf ping-pong half round trip, same size, best effort, at the same time: ");
      std::printf("median %.1f us, p99 %.1f us (median of %zu per-second figures)\n",
                  ddsperf_median, ddsperf_p99, ddsperf_medians.size());
      std::printf("  target: median ratio <= 1.5\n");
      if (secure) {
        print("plain, beside the secure   ", plain_rx);
        print("DDS Security, inline       ", secure_rx);
        std::printf("  security cost: one-way median %.1f us vs %.1f us plain (ratio %.2f)\n",
                    secure_rx.median, plain_rx.median, vs_plain);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
