#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/clock.hpp"
#include "common/rate_loop.hpp"

namespace tether {
namespace {

constexpr TimeNs kMs = 1'000'000;

TEST(SimClock, AdvancesOnlyWhenTold) {
  SimClock clock(5);
  EXPECT_EQ(clock.now(), 5);
  clock.advance(10);
  EXPECT_EQ(clock.now(), 15);
  clock.set(100);
  EXPECT_EQ(clock.now(), 100);
  EXPECT_THROW(clock.set(99), std::invalid_argument);
  EXPECT_THROW(clock.advance(-1), std::invalid_argument);
  EXPECT_EQ(clock.now(), 100);
}

TEST(SimClock, SleepUntilWakesWhenAnotherThreadAdvances) {
  SimClock clock;
  std::atomic<bool> woke{false};
  std::thread sleeper([&] {
    clock.sleepUntil(3 * kMs);
    woke = true;
  });
  clock.advance(2 * kMs);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(woke.load());  // 2 ms < 3 ms: still asleep
  clock.advance(1 * kMs);
  sleeper.join();
  EXPECT_TRUE(woke.load());
}

TEST(SteadyClock, IsMonotonic) {
  SteadyClock clock;
  TimeNs previous = clock.now();
  for (int i = 0; i < 1000; ++i) {
    const TimeNs now = clock.now();
    ASSERT_GE(now, previous);
    previous = now;
  }
  const TimeNs target = clock.now() + 2 * kMs;
  clock.sleepUntil(target);
  EXPECT_GE(clock.now(), target);
}

TEST(RateLoop, LockstepTicksExactlyOncePerPeriodOnTheGrid) {
  SimClock clock;
  std::vector<TimeNs> deadlines;
  RateLoop loop(clock, {.name = "test", .period = kMs}, [&](TimeNs d) { deadlines.push_back(d); });
  // Poll four times per period for one second: deadlines 0, 1, ..., 999 ms.
  for (int step = 0; step < 4000; ++step) {
    loop.poll();
    clock.advance(kMs / 4);
  }
  ASSERT_EQ(loop.ticks(), 1000u);
  EXPECT_EQ(loop.overruns(), 0u);
  for (std::size_t k = 0; k < deadlines.size(); ++k)
    ASSERT_EQ(deadlines[k], static_cast<TimeNs>(k) * kMs);
  const DurationStats stats = loop.periodStats();
  EXPECT_EQ(stats.count, 999u);
  EXPECT_DOUBLE_EQ(stats.min_s, 1e-3);
  EXPECT_DOUBLE_EQ(stats.max_s, 1e-3);
}

TEST(RateLoop, LateTickCountsMissedDeadlinesAndStaysOnTheGrid) {
  SimClock clock;
  std::vector<TimeNs> deadlines;
  RateLoop loop(clock, {.name = "test", .period = kMs}, [&](TimeNs d) { deadlines.push_back(d); });
  EXPECT_TRUE(loop.poll());          // t = 0
  EXPECT_FALSE(loop.poll());         // nothing due yet
  clock.advance(3 * kMs + kMs / 2);  // t = 3.5 ms: deadlines 1, 2, 3 ms have passed
  EXPECT_TRUE(loop.poll());
  EXPECT_FALSE(loop.poll());  // fires once, never twice to catch up
  EXPECT_EQ(loop.ticks(), 2u);
  EXPECT_EQ(loop.overruns(), 2u);  // 2 ms and 3 ms were skipped
  EXPECT_EQ(loop.nextDeadline(), 4 * kMs);
  clock.advance(kMs / 2);  // t = 4 ms
  EXPECT_TRUE(loop.poll());
  EXPECT_EQ(deadlines, (std::vector<TimeNs>{0, kMs, 4 * kMs}));
  const DurationStats stats = loop.periodStats();
  EXPECT_DOUBLE_EQ(stats.max_s, 3.5e-3);
  EXPECT_DOUBLE_EQ(stats.min_s, 0.5e-3);
}

TEST(RateLoop, RunSleepsOnASimulatedClockDrivenByAnotherThread) {
  SimClock clock;
  std::atomic<std::uint64_t> ticks{0};
  RateLoop loop(clock, {.name = "test", .period = 2 * kMs}, [&](TimeNs) { ticks.fetch_add(1); });
  std::thread runner([&] { loop.run(); });
  // Tick 1 happens at t = 0; then each 2 ms of simulated time gives exactly one more.
  auto wait_for = [&](std::uint64_t n) {
    while (ticks.load() < n) std::this_thread::yield();
  };
  wait_for(1);
  for (std::uint64_t k = 2; k <= 50; ++k) {
    clock.advance(kMs);  // half a period: no tick
    clock.advance(kMs);  // deadline reached
    wait_for(k);
  }
  loop.stop();
  clock.advance(2 * kMs);  // wake the sleeping loop so it sees stop()
  runner.join();
  EXPECT_EQ(ticks.load(), 50u);  // the wake-up after stop() does not tick
  EXPECT_EQ(loop.overruns(), 0u);
}

TEST(RateLoop, RejectsNonPositivePeriod) {
  SimClock clock;
  EXPECT_THROW(RateLoop(clock, {.name = "bad", .period = 0}, [](TimeNs) {}), std::invalid_argument);
}

TEST(DurationStats, OrderStatistics) {
  std::vector<TimeNs> samples;
  for (TimeNs i = 100; i >= 1; --i) samples.push_back(i * 1000);  // 1..100 us, reversed
  const DurationStats stats = durationStats(samples);
  EXPECT_EQ(stats.count, 100u);
  EXPECT_DOUBLE_EQ(stats.min_s, 1e-6);
  EXPECT_DOUBLE_EQ(stats.max_s, 100e-6);
  EXPECT_NEAR(stats.median_s, 50.5e-6, 0.51e-6);
  EXPECT_DOUBLE_EQ(stats.p99_s, 99e-6);
}

}  // namespace
}  // namespace tether
