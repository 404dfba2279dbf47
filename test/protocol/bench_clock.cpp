// bench_clock: what the two-clock bookkeeping costs per sample on the receiving thread.
//   clock_sync_add: ClockSync::add of one exchange (400 Hz synthetic exchanges, 10 s window full).
//   peer_clock_echo: PeerClock::onEcho (the SentStamps check, then add).
//   gate_shared_clock / gate_peer_clock: SampleGate::check of a fresh sample with the stamps read
//   as one clock, and through a synchronised PeerClock; their ratio, measured in the same run.
// Usage: bench_clock [--samples N] [--quick] [--json]   (logs go to stderr, the figures to stdout)
//   --quick: 10000 samples (for the suite); --json: one JSON object on stdout, nothing else there.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "common/log.hpp"
#include "protocol/clock_sync.hpp"
#include "protocol/peer_clock.hpp"
#include "protocol/validation.hpp"

namespace {

using namespace tether;

constexpr TimeNs kOffset = 3600 * kNsPerSecond;
constexpr TimeNs kPeriod = 2'500'000;  // 400 Hz

/// t1..t4 of exchange i: 150 us each way with a little deterministic jitter, 300 us dwell.
TimeExchange exchangeAt(std::uint64_t i) {
  const TimeNs t1 = kNsPerSecond + static_cast<TimeNs>(i) * kPeriod;
  const TimeNs jitter = static_cast<TimeNs>((i * 7919) % 97) * 1'000;
  const TimeNs t2 = t1 + 150'000 + jitter + kOffset;
  const TimeNs t3 = t2 + 300'000;
  return {t1, t2, t3, t3 - kOffset + 150'000 + (jitter / 2)};
}

template <typename F>
double nsPerCall(std::uint64_t n, F&& call) {
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < n; ++i) call(i);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  return std::chrono::duration<double, std::nano>(elapsed).count() / static_cast<double>(n);
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  std::uint64_t samples = 400'000;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--json") {
      json = true;
    } else if (arg == "--quick") {
      samples = 10'000;
    } else if (arg == "--samples" && i + 1 < argc) {
      const long long n = std::atoll(argv[++i]);
      if (n < 10'000) {
        std::fprintf(stderr, "bench_clock: --samples must be >= 10000 (got %s)\n", argv[i]);
        return 2;
      }
      samples = static_cast<std::uint64_t>(n);
    } else {
      std::fprintf(stderr,
                   "bench_clock: unknown argument '%s' (usage: bench_clock [--samples N] "
                   "[--quick] [--json])\n",
                   arg.c_str());
      return 2;
    }
  }
  spdlog::set_level(spdlog::level::warn);  // the peer clock's "synchronised" lines
  std::vector<std::pair<std::string, double>> figures;

  // Warm: the 10 s window full (4000 exchanges), then timed.
  ClockSync sync;
  for (std::uint64_t i = 0; i < 4000; ++i) sync.add(exchangeAt(i));
  figures.emplace_back("clock_sync_add_ns", nsPerCall(samples, [&](std::uint64_t i) {
                         sync.add(exchangeAt(4000 + i));
                       }));

  PeerClock peer("robot");
  SentStamps sent;
  auto echo = [&](std::uint64_t i) {
    const TimeExchange e = exchangeAt(i);
    sent.record(i + 1, e.local_sent);
    peer.onEcho({i + 1, e.local_sent, e.peer_received, e.peer_sent}, e.local_received, sent);
    return e.local_received;
  };
  TimeNs now = 0;
  for (std::uint64_t i = 0; i < 4000; ++i) now = echo(i);
  figures.emplace_back("peer_clock_echo_ns",
                       nsPerCall(samples, [&](std::uint64_t i) { now = echo(4000 + i); }));

  // The gates: a fresh sample every 1 ms (1 kHz targets), stamps 0.2 ms old.
  SampleGate shared("target", FreshnessLimits{});
  SampleGate across("target", FreshnessLimits{});
  across.judgeFreshnessWith(&peer);
  std::uint64_t rejected = 0;
  const double shared_ns = nsPerCall(samples, [&](std::uint64_t i) {
    const TimeNs t = now + static_cast<TimeNs>(i) * 1'000'000;
    rejected += shared.check(i + 1, t - 200'000, t, std::nullopt) ? 1 : 0;
  });
  const double across_ns = nsPerCall(samples, [&](std::uint64_t i) {
    const TimeNs t = now + static_cast<TimeNs>(i % 100) * 10'000;  // within the estimate's reach
    rejected += across.check(i + 1, t - 200'000 + kOffset, t, std::nullopt) ? 1 : 0;
  });
  figures.emplace_back("gate_shared_clock_ns", shared_ns);
  figures.emplace_back("gate_peer_clock_ns", across_ns);
  figures.emplace_back("gate_ratio_peer_over_shared", across_ns / shared_ns);
  figures.emplace_back("gate_rejected", static_cast<double>(rejected));
  figures.emplace_back("samples", static_cast<double>(samples));

  if (json) {
    std::string s = "{";
    for (std::size_t i = 0; i < figures.size(); ++i)
      s += fmt::format("{}\"{}\": {:.6g}", i ? ", " : "", figures[i].first, figures[i].second);
    std::puts((s + "}").c_str());
  } else {
    std::printf("bench_clock (%llu samples each)\n", static_cast<unsigned long long>(samples));
    for (const auto& [key, value] : figures) std::printf("  %-30s %12.3f\n", key.c_str(), value);
  }
  return rejected == 0 ? 0 : 1;
}
