// Impairment injection: statistics over 10,000 samples against the configured distributions, exact
// bandwidth and ordering behaviour, determinism, and the --impair parser's exact errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/clock.hpp"
#include "protocol/impaired_writer.hpp"
#include "protocol/impairment.hpp"
#include "protocol/impairment_stage.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;
constexpr int kSamples = 10'000;

struct Packet {
  std::uint64_t seq = 0;
  TimeNs sent = 0;
};

struct Delivery {
  std::uint64_t seq;
  TimeNs sent;
  TimeNs arrived;
};

/// Sends kSamples packets every `period` through a stage on a SimClock and runs the clock event by
/// event (each send, each due time), so every arrival time is exactly the stage's due time.
std::vector<Delivery> run(const ImpairmentConfig& config, TimeNs period = kMs,
                          int samples = kSamples) {
  SimClock clock(1000 * kMs);
  ImpairmentStage<Packet> stage(config, 2 * static_cast<std::size_t>(samples));
  std::vector<Delivery> out;
  out.reserve(2 * static_cast<std::size_t>(samples));
  auto deliver = [&](const Packet& p) {
    out.push_back({p.seq, p.sent, clock.now()});
  };
  const TimeNs start = clock.now();
  int sent = 0;
  while (sent < samples || stage.pending() > 0) {
    const TimeNs next_send = sent < samples ? start + sent * period : INT64_MAX;
    const TimeNs next_due = stage.nextDue().value_or(INT64_MAX);
    clock.set(std::max(clock.now(), std::min(next_send, next_due)));
    stage.release(clock.now(), deliver);
    if (sent < samples && clock.now() == next_send) {
      stage.submit(Packet{static_cast<std::uint64_t>(sent + 1), clock.now()}, clock.now());
      ++sent;
      stage.release(clock.now(), deliver);
    }
  }
  return out;
}

struct Moments {
  double mean = 0.0;
  double sd = 0.0;
  double min = 0.0;
  double max = 0.0;
};

Moments delayMoments(const std::vector<Delivery>& d) {
  Moments m;
  m.min = 1e300;
  m.max = -1e300;
  for (const Delivery& x : d) {
    const double v = static_cast<double>(x.arrived - x.sent);
    m.mean += v;
    m.min = std::min(m.min, v);
    m.max = std::max(m.max, v);
  }
  m.mean /= static_cast<double>(d.size());
  for (const Delivery& x : d) m.sd += std::pow(static_cast<double>(x.arrived - x.sent) - m.mean, 2);
  m.sd = std::sqrt(m.sd / static_cast<double>(d.size() - 1));
  return m;
}

TEST(ProtocolImpairment, UniformJitterMatchesMeanAndSpread) {
  const auto d = run(parseImpairment("delay=50ms,jitter=10ms,reorder=on,seed=7"));
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kSamples));
  const Moments m = delayMoments(d);
  // Uniform on [40, 60] ms: sd 10/sqrt(3) = 5.774 ms; standard error of the mean 0.058 ms.
  EXPECT_NEAR(m.mean, 50.0 * kMs, 0.25 * kMs);
  EXPECT_NEAR(m.sd, 10.0 / std::sqrt(3.0) * kMs, 0.03 * 5.774 * kMs);
  EXPECT_GE(m.min, 40.0 * kMs);
  EXPECT_LE(m.max, 60.0 * kMs);
  EXPECT_LT(m.min, 40.1 * kMs);  // the support is covered, not a narrower one
  EXPECT_GT(m.max, 59.9 * kMs);
}

TEST(ProtocolImpairment, NormalJitterMatchesMeanSpreadAndShape) {
  const auto d = run(parseImpairment("delay=50ms,jitter=5ms,dist=normal,reorder=on,seed=3"));
  ASSERT_EQ(d.size(), static_cast<std::size_t>(kSamples));
  const Moments m = delayMoments(d);
  EXPECT_NEAR(m.mean, 50.0 * kMs, 0.2 * kMs);  // standard error 0.05 ms
  EXPECT_NEAR(m.sd, 5.0 * kMs, 0.03 * 5.0 * kMs);
  int within_one_sigma = 0;
  for (const Delivery& x : d)
    within_one_sigma += std::abs(static_cast<double>(x.arrived - x.sent) - 50.0 * kMs) <= 5.0 * kMs;
  // Normal: 68.27 % within one sigma (a uniform of the same sd would give 57.7 %).
  EXPECT_NEAR(within_one_sigma / static_cast<double>(kSamples), 0.6827, 0.02);
}

TEST(ProtocolImpairment, BernoulliLossRate) {
  const auto d = run(parseImpairment("loss=5%,seed=11"));
  const double loss = 1.0 - static_cast<double>(d.size()) / kSamples;
  EXPECT_NEAR(loss, 0.05, 0.009);  // 4 standard errors (0.22 %)
  // Without delay every delivered packet arrives when sent.
  for (const Delivery& x : d) ASSERT_EQ(x.arrived, x.sent);
}

TEST(ProtocolImpairment, GilbertElliottBurstsMatchTheChain) {
  // Bad state loses everything, good state nothing: loss runs are bad-state runs, geometric with
  // mean 1 / p_bg = 5, and the loss rate is P(bad) = p_gb / (p_gb + p_bg) = 0.01 / 0.21 = 4.76 %.
  const auto d = run(parseImpairment("ge=1%:20%:0:1,seed=5"));
  std::vector<bool> got(kSamples + 1, false);
  for (const Delivery& x : d) got[x.seq] = true;
  std::vector<int> bursts;
  int run_length = 0;
  for (int seq = 1; seq <= kSamples; ++seq) {
    if (!got[static_cast<std::size_t>(seq)]) {
      ++run_length;
    } else if (run_length > 0) {
      bursts.push_back(run_length);
      run_length = 0;
    }
  }
  if (run_length > 0) bursts.push_back(run_length);
  const double loss = 1.0 - static_cast<double>(d.size()) / kSamples;
  double mean_burst = 0.0;
  int ones = 0;
  for (int b : bursts) {
    mean_burst += b;
    ones += b == 1;
  }
  mean_burst /= static_cast<double>(bursts.size());
  ASSERT_GT(bursts.size(), 50u);
  EXPECT_NEAR(loss, 0.0476, 0.015);
  EXPECT_NEAR(mean_burst, 5.0, 1.5);  // Bernoulli loss at this rate would give 1.05
  // Geometric: P(run = 1) = p_bg = 0.2.
  EXPECT_NEAR(ones / static_cast<double>(bursts.size()), 0.2, 0.12);
}

TEST(ProtocolImpairment, DuplicationRateAndCopies) {
  const auto d = run(parseImpairment("dup=10%,seed=2"));
  const double extra = static_cast<double>(d.size()) / kSamples - 1.0;
  EXPECT_NEAR(extra, 0.10, 0.012);  // 4 standard errors (0.3 %)
  for (std::size_t i = 1; i < d.size(); ++i)
    ASSERT_LE(d[i - 1].seq, d[i].seq);  // no delay: in order
}

TEST(ProtocolImpairment, ReorderOffKeepsOrderReorderOnDoesNot) {
  const auto fifo = run(parseImpairment("delay=20ms,jitter=10ms,reorder=off,seed=4"));
  ASSERT_EQ(fifo.size(), static_cast<std::size_t>(kSamples));
  for (std::size_t i = 1; i < fifo.size(); ++i) {
    ASSERT_EQ(fifo[i].seq, fifo[i - 1].seq + 1);
    ASSERT_GE(fifo[i].arrived - fifo[i].sent, 10 * kMs);  // never earlier than its own draw allows
  }
  const auto free = run(parseImpairment("delay=20ms,jitter=10ms,reorder=on,seed=4"));
  int overtaken = 0;
  for (std::size_t i = 1; i < free.size(); ++i) overtaken += free[i].seq < free[i - 1].seq;
  // 1 ms apart with +-10 ms jitter: most neighbours swap with probability close to 1/2.
  EXPECT_GT(overtaken, kSamples / 4);
}

TEST(ProtocolImpairment, BandwidthSerialisesPackets) {
  // 125 bytes at 1 Mbit/s: exactly 1 ms on the wire each; ten sent at once leave one per ms.
  ImpairmentModel model(parseImpairment("rate=1Mbit,delay=5ms"));
  for (int i = 1; i <= 10; ++i) {
    const PacketFate f = model.schedule(0, 125);
    ASSERT_EQ(f.copies, 1);
    EXPECT_EQ(f.due[0], i * kMs + 5 * kMs);
  }
  // After the queue drained, a packet waits only for its own serialisation.
  EXPECT_EQ(model.schedule(100 * kMs, 125).due[0], 106 * kMs);
}

TEST(ProtocolImpairment, DeterministicForASeed) {
  const std::string spec =
      "delay=30ms,jitter=8ms,dist=normal,loss=3%,ge=0.02:0.3:0:0.8,dup=2%,reorder=on";
  const auto a = run(parseImpairment(spec + ",seed=9"), kMs, 2000);
  const auto b = run(parseImpairment(spec + ",seed=9"), kMs, 2000);
  const auto c = run(parseImpairment(spec + ",seed=10"), kMs, 2000);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].seq, b[i].seq);
    ASSERT_EQ(a[i].arrived, b[i].arrived);
  }
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].arrived != c[i].arrived;
  EXPECT_TRUE(differs);
}

TEST(ProtocolImpairment, StageOverflowDropsAndCounts) {
  ImpairmentStage<Packet> stage(parseImpairment("delay=1s"), 8);
  for (int i = 0; i < 10; ++i) stage.submit(Packet{static_cast<std::uint64_t>(i), 0}, 0);
  EXPECT_EQ(stage.pending(), 8u);
  EXPECT_EQ(stage.overflowDrops(), 2u);
  EXPECT_EQ(stage.release(kNsPerSecond - 1, [](const Packet&) {}), 0u);
  EXPECT_EQ(stage.release(kNsPerSecond, [](const Packet&) {}), 8u);
}

TEST(ProtocolImpairmentParser, ParsesEveryKey) {
  const ImpairmentConfig c = parseImpairment(
      "delay=50ms,jitter=10ms,loss=5%,seed=1,ge=0.01:0.2:0:1,reorder=on,dup=1%,rate=2Mbit,dist="
      "normal");
  EXPECT_EQ(c.delay, 50 * kMs);
  EXPECT_EQ(c.jitter, 10 * kMs);
  EXPECT_DOUBLE_EQ(c.loss, 0.05);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_TRUE(c.ge.enabled);
  EXPECT_DOUBLE_EQ(c.ge.p_gb, 0.01);
  EXPECT_DOUBLE_EQ(c.ge.p_bg, 0.2);
  EXPECT_DOUBLE_EQ(c.ge.loss_good, 0.0);
  EXPECT_DOUBLE_EQ(c.ge.loss_bad, 1.0);
  EXPECT_TRUE(c.reorder);
  EXPECT_DOUBLE_EQ(c.duplicate, 0.01);
  EXPECT_DOUBLE_EQ(c.rate_bps, 2e6);
  EXPECT_EQ(c.distribution, JitterDistribution::kNormal);
  EXPECT_EQ(parseImpairment("delay=1.5s").delay, 1'500'000'000);
  EXPECT_EQ(parseImpairment("delay=250us").delay, 250'000);
  EXPECT_DOUBLE_EQ(parseImpairment("loss=0.25").loss, 0.25);
  EXPECT_DOUBLE_EQ(parseImpairment("rate=64kbit").rate_bps, 64e3);
  EXPECT_FALSE(parseImpairment("").active());
  EXPECT_FALSE(parseImpairment("none").active());
  // describe() is a canonical string that parses back to the same configuration.
  const ImpairmentConfig back = parseImpairment(c.describe());
  EXPECT_EQ(back.describe(), c.describe());
  EXPECT_EQ(c.describe(),
            "delay=50ms,jitter=10ms,dist=normal,loss=5%,ge=0.01:0.2:0:1,reorder=on,dup=1%,rate="
            "2Mbit,seed=1");
}

TEST(ProtocolImpairmentParser, ErrorsNameTheBadToken) {
  auto error = [](const std::string& text, const std::string& option = "--impair") {
    try {
      parseImpairment(text, option);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("delay=50xs"),
            "--impair \"delay=50xs\": bad duration 'delay=50xs': unknown unit 'xs' (use ns, us, ms "
            "or s)");
  EXPECT_EQ(error("delay=50"),
            "--impair \"delay=50\": bad duration 'delay=50': missing unit (use ns, us, ms or s)");
  EXPECT_EQ(error("jitter=fast"),
            "--impair \"jitter=fast\": bad duration 'jitter=fast': not a number (e.g. 50ms)");
  EXPECT_EQ(error("delay=-5ms"),
            "--impair \"delay=-5ms\": bad duration 'delay=-5ms': must be >= 0");
  EXPECT_EQ(error("delay=5ms,loss=150%"),
            "--impair \"delay=5ms,loss=150%\": bad probability 'loss=150%': must be in [0, 1] (0% "
            "to 100%)");
  EXPECT_EQ(
      error("dup=lots"),
      "--impair \"dup=lots\": bad probability 'dup=lots': not a probability (e.g. 5% or 0.05)");
  EXPECT_EQ(error("delay=5ms,lag=3ms"),
            "--impair \"delay=5ms,lag=3ms\": unknown key 'lag' in 'lag=3ms' (keys: delay, jitter, "
            "dist, loss, ge, "
            "reorder, dup, rate, seed)");
  EXPECT_EQ(error("delay=5ms,,loss=1%"),
            "--impair \"delay=5ms,,loss=1%\": empty item (two commas, or a comma at either end)");
  EXPECT_EQ(error("delay"), "--impair \"delay\": 'delay' is not key=value");
  EXPECT_EQ(error("delay=1ms,delay=2ms"), "--impair \"delay=1ms,delay=2ms\": 'delay' given twice");
  EXPECT_EQ(error("ge=0.1:0.2"),
            "--impair \"ge=0.1:0.2\": bad Gilbert-Elliott loss 'ge=0.1:0.2': needs 4 fields "
            "p_gb:p_bg:loss_good:loss_bad (got 2)");
  EXPECT_EQ(error("ge=0.1:x:0:1"),
            "--impair \"ge=0.1:x:0:1\": bad Gilbert-Elliott loss 'ge=0.1:x:0:1': field p_bg 'x' "
            "not a probability "
            "(e.g. 5% or 0.05)");
  EXPECT_EQ(error("reorder=yes"),
            "--impair \"reorder=yes\": bad switch 'reorder=yes': use on or off");
  EXPECT_EQ(error("dist=gauss"),
            "--impair \"dist=gauss\": bad distribution 'dist=gauss': use uniform or normal");
  EXPECT_EQ(error("rate=2Mb"),
            "--impair \"rate=2Mb\": bad rate 'rate=2Mb': unknown unit 'Mb' (use bit, kbit, Mbit or "
            "Gbit)");
  EXPECT_EQ(error("rate=0Mbit"), "--impair \"rate=0Mbit\": bad rate 'rate=0Mbit': must be > 0");
  EXPECT_EQ(error("seed=-1"), "--impair \"seed=-1\": bad seed 'seed=-1': not an unsigned integer");
  EXPECT_EQ(error("seed=12a"),
            "--impair \"seed=12a\": bad seed 'seed=12a': not an unsigned integer");
  EXPECT_EQ(
      error("loss=x", "--impair-up"),
      "--impair-up \"loss=x\": bad probability 'loss=x': not a probability (e.g. 5% or 0.05)");
}

TEST(ProtocolImpairmentParser, DirectionsOverrideTheSharedString) {
  const LinkImpairment both = parseLinkImpairment("delay=10ms,seed=4", "", "");
  EXPECT_EQ(both.up.delay, 10 * kMs);
  EXPECT_EQ(both.down.delay, 10 * kMs);
  EXPECT_EQ(both.up.seed, 4u);
  EXPECT_EQ(both.down.seed, 5u);  // the directions do not lose the same packets
  const LinkImpairment split = parseLinkImpairment("delay=10ms", "delay=30ms", "");
  EXPECT_EQ(split.up.delay, 30 * kMs);
  EXPECT_EQ(split.down.delay, 10 * kMs);
  const LinkImpairment only_down = parseLinkImpairment("", "", "loss=50%");
  EXPECT_FALSE(only_down.up.active());
  EXPECT_DOUBLE_EQ(only_down.down.loss, 0.5);
}

TEST(ProtocolImpairment, InboxReleasesOnTheSimulatedClock) {
  SimClock clock(0);
  ImpairedInbox<Packet> inbox(parseImpairment("delay=5ms,loss=50%,seed=8"), clock);
  std::vector<std::uint64_t> got;
  for (std::uint64_t i = 1; i <= 1000; ++i) {
    inbox.submit(Packet{i, clock.now()});
    clock.advance(kMs);
    inbox.release([&](const Packet& p) {
      EXPECT_EQ(clock.now() - p.sent, 5 * kMs);  // released on the tick it is due, not later
      got.push_back(p.seq);
    });
  }
  const ImpairmentStats st = inbox.stats();
  EXPECT_EQ(st.submitted, 1000u);
  EXPECT_EQ(st.delivered + st.lost + st.pending, 1000u);
  EXPECT_EQ(got.size(), st.delivered);
  EXPECT_NEAR(static_cast<double>(st.lost) / 1000.0, 0.5, 0.07);
  EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
}

}  // namespace
}  // namespace tether
