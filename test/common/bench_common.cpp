// bench_common: the common library's real-time building blocks.
//   rate_loop_1khz: a 1 kHz RateLoop on the wall clock; measured period min/median/p99/max,
//   overruns. triple_buffer: cost of one write+publish and one update+read of a policy-sized value
//                  (36x30 gains for 67 nodes would be larger; a 4 KiB struct stands for a wrench
//                  sample, a 64 KiB one for a small policy), single thread, and the read cost while
//                  a second thread writes.
// Usage: bench_common [--seconds S] [--quick] [--json]
//   --quick: 1 s of the rate loop and a tenth of the buffer operations (seconds, for the suite).
//   --json: one JSON object on stdout, nothing else there.

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "common/clock.hpp"
#include "common/rate_loop.hpp"
#include "common/triple_buffer.hpp"

namespace {

using namespace tether;

struct Figures {
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, double>>>> cases;
  void add(const std::string& name, std::vector<std::pair<std::string, double>> figures) {
    cases.emplace_back(name, std::move(figures));
  }
};

void benchRateLoop(double seconds, Figures& out) {
  SteadyClock clock;
  RateLoop* loop_ptr = nullptr;
  const auto ticks_wanted = static_cast<std::uint64_t>(seconds * 1000);
  RateLoop loop(clock, {.name = "bench 1 kHz", .period = 1'000'000, .realtime_priority = 80},
                [&](TimeNs) {
                  if (loop_ptr->ticks() >= ticks_wanted) loop_ptr->stop();
                });
  loop_ptr = &loop;
  loop.run();
  const DurationStats stats = loop.periodStats();
  out.add("rate_loop_1khz", {{"period_min_us", stats.min_s * 1e6},
                             {"period_median_us", stats.median_s * 1e6},
                             {"period_p99_us", stats.p99_s * 1e6},
                             {"period_max_us", stats.max_s * 1e6},
                             {"overruns", static_cast<double>(loop.overruns())},
                             {"ticks", static_cast<double>(loop.ticks())},
                             {"sched_fifo", loop.realtimeScheduling() ? 1.0 : 0.0}});
}

template <std::size_t Bytes>
struct Blob {
  unsigned char data[Bytes];
};

template <std::size_t Bytes>
void benchTripleBuffer(const std::string& name, int ops, Figures& out) {
  SteadyClock clock;
  TripleBuffer<Blob<Bytes>> buffer;
  std::vector<double> write_ns, read_ns;
  for (int rep = 0; rep < 5; ++rep) {
    TimeNs t0 = clock.now();
    for (int i = 0; i < ops; ++i) {
      buffer.writeSlot().data[i % Bytes] = static_cast<unsigned char>(i);
      buffer.publish();
    }
    TimeNs t1 = clock.now();
    write_ns.push_back(static_cast<double>(t1 - t0) / ops);
    volatile unsigned sink = 0;
    t0 = clock.now();
    for (int i = 0; i < ops; ++i) {
      buffer.writeSlot().data[0] = static_cast<unsigned char>(i);
      buffer.publish();
      sink = sink + buffer.latest().data[0];
    }
    t1 = clock.now();
    read_ns.push_back(static_cast<double>(t1 - t0) / ops - write_ns.back());
  }
  std::sort(write_ns.begin(), write_ns.end());
  std::sort(read_ns.begin(), read_ns.end());

  // Contended: one thread publishes whole copies, the reader measures update()+read() of a byte.
  std::atomic<bool> done{false};
  std::thread writer([&] {
    Blob<Bytes> value{};
    while (!done.load(std::memory_order_relaxed)) {
      value.data[0]++;
      buffer.write(value);
    }
  });
  while (!buffer.update()) {
  }
  std::uint64_t updates = 0;
  unsigned checksum = 0;
  const TimeNs t0 = clock.now();
  for (int i = 0; i < ops; ++i) {
    updates += buffer.update();
    checksum += buffer.read().data[0];
  }
  const TimeNs t1 = clock.now();
  volatile unsigned keep = checksum;  // keeps the reads
  (void)keep;
  done = true;
  writer.join();
  out.add(name, {{"publish_ns", write_ns[2]},
                 {"take_ns", std::max(0.0, read_ns[2])},
                 {"contended_update_ns", static_cast<double>(t1 - t0) / ops},
                 {"contended_fresh_ratio", static_cast<double>(updates) / ops}});
}

void print(const Figures& figures, bool json) {
  if (json) {
    std::string s = "{";
    for (std::size_t c = 0; c < figures.cases.size(); ++c) {
      s += fmt::format("{}\"{}\": {{", c ? ", " : "", figures.cases[c].first);
      const auto& f = figures.cases[c].second;
      for (std::size_t i = 0; i < f.size(); ++i)
        s += fmt::format("{}\"{}\": {:.6g}", i ? ", " : "", f[i].first, f[i].second);
      s += "}";
    }
    std::puts((s + "}").c_str());
    return;
  }
  for (const auto& [name, f] : figures.cases) {
    std::printf("%s\n", name.c_str());
    for (const auto& [key, value] : f) std::printf("  %-24s %12.3f\n", key.c_str(), value);
  }
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  double seconds = 5.0;
  int ops = 200'000;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--json") {
      json = true;
    } else if (arg == "--quick") {
      seconds = 1.0;
      ops = 20'000;
    } else if (arg == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
      if (!(seconds > 0)) {
        std::fprintf(stderr, "bench_common: --seconds must be > 0 (got %s)\n", argv[i]);
        return 2;
      }
    } else {
      std::fprintf(
          stderr,
          "bench_common: unknown argument '%s' (usage: bench_common [--seconds S] [--quick] "
          "[--json])\n",
          arg.c_str());
      return 2;
    }
  }
  Figures figures;
  benchRateLoop(seconds, figures);
  benchTripleBuffer<64>("triple_buffer_64B", ops, figures);
  benchTripleBuffer<4096>("triple_buffer_4KiB", ops, figures);
  benchTripleBuffer<65536>("triple_buffer_64KiB", ops, figures);
  print(figures, json);
  return 0;
}
