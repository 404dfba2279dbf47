// Cyclone's log lines through Tether's budget: a real-time loop's thread (one that asked for
// real-time scheduling) only counts its lines, without the budget's lock, which a normal thread
// may hold while it writes a line (when a network path is cut, every write of a loop's DDS writer
// fails and logs, at the loop's rate); a normal thread's line is forwarded. Label unit.

#include <thread>

#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsrt/log.h>

#include "common/rate_loop.hpp"
#include "protocol/dds_config.hpp"
#include "test/util/log_capture.hpp"

namespace tether {
namespace {

void cycloneError(const char* text) {
  dds_log(DDS_LC_ERROR, __FILE__, __LINE__, DDS_FUNCTION, "%s\n", text);
}

TEST(CycloneLogBudget, ARealtimeThreadsLinesAreCountedNotWrittenAndANormalThreadsAre) {
  routeCycloneLog();
  test::LogCapture log;
  const CycloneLogCounts before = cycloneLogCounts();
  std::thread loop([] {
    requestRealtimeScheduling(1, "the budget test's loop");  // flagged whether granted or not
    ASSERT_TRUE(onRealtimeThread());
    for (int i = 0; i < 100; ++i) cycloneError("a send failed in the loop");
  });
  loop.join();
  const CycloneLogCounts counted = cycloneLogCounts();
  EXPECT_EQ(counted.forwarded, before.forwarded);
  EXPECT_EQ(counted.suppressed, before.suppressed + 100);
  EXPECT_TRUE(log.linesWith("a send failed in the loop", spdlog::level::err).empty());

  std::thread normal([] {
    requestRealtimeScheduling(1, "the budget test's loop");
    requestNormalScheduling(0);  // back to normal: it writes its lines again
    EXPECT_FALSE(onRealtimeThread());
    cycloneError("a send failed in a normal thread");
  });
  normal.join();
  EXPECT_FALSE(onRealtimeThread());  // the test's own thread never asked
  const CycloneLogCounts after = cycloneLogCounts();
  EXPECT_EQ(after.forwarded, counted.forwarded + 1);
  EXPECT_EQ(after.suppressed, counted.suppressed);
  const auto said = log.linesWith("a send failed in a normal thread", spdlog::level::err);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0], "Cyclone DDS: a send failed in a normal thread");
}

}  // namespace
}  // namespace tether
