// Link metrics against hand-counted losses, reorders, duplicates and the RFC 3550 recursion.
#include <gtest/gtest.h>

#include <cmath>

#include "protocol/link_metrics.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

TEST(ProtocolLinkMetrics, CountsLossReorderDuplicatesAndLatency) {
  LinkMetrics m;
  const TimeNs t0 = 5000 * kMs;
  auto send = [&](std::uint64_t seq, TimeNs extra = 0) {
    const TimeNs stamp = t0 + static_cast<TimeNs>(seq) * kMs;
    m.onSample(seq, stamp, stamp + 2 * kMs + extra);
  };
  for (std::uint64_t seq = 1; seq <= 100; ++seq) {
    if (seq == 10 || seq == 20 || seq == 30 || seq == 40) continue;  // lost (40 arrives late)
    send(seq);
    if (seq == 41) send(40, 0);  // reordered after 41
    if (seq == 50) send(50);     // duplicate
  }
  const LinkStatsSnapshot& s = m.snapshot();
  EXPECT_EQ(s.received, 98u);
  EXPECT_EQ(s.lost, 3u);
  EXPECT_EQ(s.reordered, 1u);
  EXPECT_EQ(s.duplicates, 1u);
  // Every sample, the late one included, spent exactly 2 ms in transit: zero jitter.
  EXPECT_DOUBLE_EQ(s.jitter_s, 0.0);

  tether_LinkStats wire{};
  s.toWire(wire);
  EXPECT_EQ(wire.lost, 3u);
  EXPECT_EQ(wire.reordered, 1u);
  EXPECT_EQ(wire.duplicates, 1u);
  EXPECT_EQ(wire.received, 98u);
}

TEST(ProtocolLinkMetrics, WindowRateLatencyAndRoundTrip) {
  LinkMetrics m(kNsPerSecond);
  const TimeNs t0 = 1000 * kMs;
  // 1001 samples at 1 kHz with transit 1 ms and 1.5 ms alternately (arrivals stay in order), a
  // round trip of 4 ms each.
  for (int k = 0; k <= 1000; ++k) {
    const TimeNs stamp = t0 + k * kMs;
    const TimeNs transit = k % 2 == 0 ? kMs : 3 * kMs / 2;
    m.onSample(static_cast<std::uint64_t>(k + 1), stamp, stamp + transit);
    if (k < 1000) m.onRoundTrip(4 * kMs);
  }
  const LinkStatsSnapshot& s = m.snapshot();
  // The window opened at the first arrival (t0 + 1 ms) and closed at arrival 1000 (t0 + 1001 ms),
  // holding arrivals 0..999: 1000 samples in 1.000 s.
  EXPECT_NEAR(s.rate_hz, 1000.0, 1e-9);
  EXPECT_NEAR(s.latency_mean_s, 1.25e-3, 1e-12);  // half at 1 ms, half at 1.5 ms
  EXPECT_NEAR(s.latency_max_s, 1.5e-3, 1e-12);
  EXPECT_NEAR(s.rtt_mean_s, 4e-3, 1e-12);
  // RFC 3550: |D| = 0.5 ms at every step after the first: J_n = 0.5 ms (1 - (15/16)^n).
  const double expected = 0.5e-3 * (1.0 - std::pow(15.0 / 16.0, 1000));
  EXPECT_NEAR(s.jitter_s, expected, 1e-12);
  EXPECT_EQ(s.lost, 0u);
}

TEST(ProtocolLinkMetrics, LossSurvivesSenderRestart) {
  LinkMetrics m;
  for (std::uint64_t seq = 1; seq <= 3000; ++seq) {
    if (seq % 100 == 0) continue;  // 30 lost
    m.onSample(seq, 0, 0);
  }
  for (std::uint64_t seq = 1; seq <= 50; ++seq) {
    if (seq == 7) continue;  // 1 lost after the restart
    m.onSample(seq, 0, 0);
  }
  EXPECT_EQ(m.snapshot().restarts, 1u);
  // 3000 was lost too, but a loss at the end shows only once a later number arrives: the highest
  // before the restart was 2999, so 29 losses there, plus 1 after.
  EXPECT_EQ(m.snapshot().lost, 29u + 1u);
  EXPECT_EQ(m.snapshot().received, 2970u + 49u);
}

}  // namespace
}  // namespace tether
